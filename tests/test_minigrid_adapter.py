"""The MiniGrid adapter: the egocentric view projected into the map (checked against MiniGrid's
fully observable grid), the inventory, the timesteps every action costs, episode ends."""

from __future__ import annotations

from dataclasses import replace

import pytest

pytest.importorskip("minigrid")
pytest.importorskip("gymnasium")

from minigrid.wrappers import FullyObsWrapper  # noqa: E402

from nace_cli.adapters.minigrid import (  # noqa: E402
    AGENT_GLYPH, CARRIED, HEADING, MiniGridWorld, glyph_of)
from nace_cli.agent.agent import NaceAgent  # noqa: E402
from nace_cli.agent.config import AgentConfig  # noqa: E402
from nace_cli.errors import TargetError  # noqa: E402
from nace_cli.runner import AgentRun  # noqa: E402
from nace_cli.study.evaluation import EvalSettings, evaluate_run, run_figure  # noqa: E402

AGENT_TYPE = 10


def full_truth(world: MiniGridWorld) -> list[str]:
    """MiniGrid's fully observable grid as glyph rows, the agent as '@'."""
    image = FullyObsWrapper(world.env).observation({})["image"]  # indexed [x, y]
    return ["".join(AGENT_GLYPH if image[x, y, 0] == AGENT_TYPE else
                    glyph_of(*(int(v) for v in image[x, y])) for x in range(image.shape[0]))
            for y in range(image.shape[1])]


def place(world: MiniGridWorld, row: int, col: int, heading: str):
    world.core.agent_pos = (col, row)
    world.core.agent_dir = HEADING[heading]
    return world.look()


def find(world: MiniGridWorld, glyph: str) -> tuple[int, int]:
    for r, line in enumerate(world.full_grid()):
        if glyph in line:
            return r, line.index(glyph)
    raise AssertionError(f"no {glyph!r} in the grid")


@pytest.mark.parametrize("heading", ["right", "down", "left", "up"])
def test_the_view_lands_on_the_map_where_the_full_grid_has_it(heading):
    world = MiniGridWorld("MiniGrid-DoorKey-8x8-v0")
    world.reset(3)
    truth = full_truth(world)
    # stand in the middle of the left room, so that the view reaches walls, key and door
    row, col = next((r, c) for r in range(2, 6) for c in range(2, 4) if truth[r][c] == " ")
    observation = place(world, row, col, heading)
    truth = full_truth(world)
    top, left = observation.origin
    seen = {(top + r, left + c): glyph for r, line in enumerate(observation.window)
            for c, glyph in enumerate(line) if glyph != "."}
    assert seen[(row, col)] == AGENT_GLYPH and observation.agent == (row, col)
    for (r, c), glyph in seen.items():
        assert truth[r][c] == glyph, (heading, (r, c))
    # exactly the cells MiniGrid itself counts as visible, found by its own world-to-view map
    _, visible = world.core.gen_obs_grid()
    expected = set()
    for r in range(len(truth)):
        for c in range(len(truth[0])):
            view = world.core.relative_coords(c, r)
            if view is not None and visible[view[0], view[1]]:
                expected.add((r, c))
    assert set(seen) == expected
    ahead = {"right": (0, 6), "down": (6, 0), "left": (0, -6), "up": (-6, 0)}[heading]
    behind = (row - ahead[0] // 6, col - ahead[1] // 6)
    assert behind not in seen  # the egocentric view never shows what is behind the agent


def test_hidden_cells_are_not_seen_and_the_map_keeps_them_unknown():
    world = MiniGridWorld("MiniGrid-DoorKey-8x8-v0")
    world.reset(3)
    door = find(world, "Y")
    observation = place(world, door[0], door[1] - 1, "right")  # facing the locked door
    top, left = observation.origin
    seen = {(top + r, left + c) for r, line in enumerate(observation.window)
            for c, glyph in enumerate(line) if glyph != "."}
    assert observation.window[door[0] - top][door[1] - left] == "Y"
    assert (door[0], door[1] + 1) not in seen  # the other room, behind the door
    assert world.full_grid()[door[0]][door[1] + 1] == " "
    agent = NaceAgent(world.spec, AgentConfig(), seed=0)
    agent.start(observation)
    assert agent.belief.rows()[door[0]][door[1] + 1] == "."


def test_moving_costs_one_timestep_per_turn_and_one_for_the_step():
    world = MiniGridWorld("MiniGrid-Empty-8x8-v0")
    world.reset(0)
    place(world, 3, 3, "right")
    costs = []
    for action in ("right", "down", "up", "left", "left"):
        observation = world.step(action)
        costs.append(observation.timesteps)
        assert observation.payoff == 0.0 and not observation.episode_end
    assert costs == [1, 2, 3, 2, 1]  # no turn, a quarter, a half, a quarter, none
    assert world.core.step_count == sum(costs) == world.steps
    assert world.agent_cell() == (3, 2)


def test_walking_into_a_wall_turns_and_bumps():
    world = MiniGridWorld("MiniGrid-Empty-5x5-v0")
    world.reset(0)
    place(world, 1, 1, "right")
    observation = world.step("up")
    assert observation.timesteps == 2 and observation.agent == (1, 1)
    assert world.core.agent_dir == HEADING["up"]


def test_the_key_becomes_the_inventory_and_opens_the_door_of_its_colour():
    world = MiniGridWorld("MiniGrid-DoorKey-5x5-v0")
    world.reset(1)
    key = find(world, "y")
    door = find(world, "Y")
    # stand above the key (inside the left room), facing right, then walk down into it
    assert world.full_grid()[key[0] - 1][key[1]] == " "
    before = place(world, key[0] - 1, key[1], "right")
    assert before.values == (0, 0)
    observation = world.step("down")
    assert observation.timesteps == 3  # turn, pick up, step forward
    assert observation.values == (0, 1 + CARRIED.index("y"))
    assert all(isinstance(v, int) and not hasattr(v, "dtype") for v in observation.values)
    assert observation.agent == key and world.full_grid()[key[0]][key[1]] == " "
    assert "picked up yellow key" in observation.events
    labels = {(name, value): label for name, value, label in world.spec.value_labels}
    assert labels[("carrying", observation.values[1])] == "yellow key"
    assert labels[("carrying", 0)] == "nothing"
    # stand left of the door facing it: a toggle with the key opens it, and the agent walks in
    place(world, door[0], door[1] - 1, "right")
    observation = world.step("right")
    assert observation.timesteps == 2  # toggle, step forward
    assert observation.agent == door
    assert "opened the yellow door" in observation.events
    assert world.full_grid()[door[0]][door[1]] == "/"
    assert observation.values[1] == 1 + CARRIED.index("y")  # MiniGrid keeps the key
    observation = world.step("right")  # leaving the door: the cell left behind is reported
    top, left = observation.origin
    assert observation.window[door[0] - top][door[1] - left] == "/"


def test_a_locked_door_without_the_key_is_not_toggled():
    world = MiniGridWorld("MiniGrid-DoorKey-5x5-v0")
    world.reset(1)
    door = find(world, "Y")
    place(world, door[0], door[1] - 1, "right")
    observation = world.step("right")
    assert observation.timesteps == 1 and observation.agent == (door[0], door[1] - 1)
    assert world.full_grid()[door[0]][door[1]] == "Y"


def test_the_goal_ends_the_episode_with_minigrid_reward_and_a_reset_starts_over():
    world = MiniGridWorld("MiniGrid-Empty-5x5-v0")
    start = world.reset(0)
    assert start.timesteps == 0 and start.agent == (1, 1) and start.values == (0, 0)
    total = 0
    observation = start
    for action in ("right", "right", "down", "down"):
        observation = world.step(action)
        total += observation.timesteps
    assert observation.episode_end and observation.reward == 1
    assert observation.values[0] == 1 and "goal reached" in observation.events
    assert total == 5
    assert observation.payoff == pytest.approx(1 - 0.9 * 5 / world.core.max_steps)
    with pytest.raises(RuntimeError):
        world.step("up")
    again = world.reset()
    assert again.agent == (1, 1) and again.values == (0, 0) and not again.episode_end


def test_lava_costs_a_point_and_ends_the_episode():
    world = MiniGridWorld("MiniGrid-LavaGapS5-v0")
    world.reset(0)
    lava = find(world, "~")
    place(world, lava[0], lava[1] - 1, "right")
    observation = world.step("right")
    assert observation.reward == -1 and observation.values[0] == -1
    assert observation.episode_end and observation.payoff == 0.0
    assert "fell into lava" in observation.events


def test_running_out_of_time_ends_the_episode_as_a_time_out():
    world = MiniGridWorld("MiniGrid-Empty-8x8-v0")
    world.reset(0)
    world.core.max_steps = 3
    assert not world.step("down").episode_end  # turn, step
    observation = world.step("down")
    assert observation.episode_end and observation.reward == 0
    assert "time out" in observation.events and "goal reached" not in observation.events


@pytest.mark.parametrize("recall", [False, True])
def test_an_episode_boundary_clears_the_map_and_keeps_the_rules(recall):
    """Empty-5x5 begins every episode the same way: with ``recall_layouts`` the agent
    believes the rest of the room is as it saw it last time, else it starts from its view."""
    world = MiniGridWorld("MiniGrid-Empty-5x5-v0")
    agent = NaceAgent(world.spec, AgentConfig(recall_layouts=recall), seed=0)
    agent.start(world.reset(0))
    for action in ("right", "right", "down", "down"):
        agent.decide()
        agent.learn(world.step(action))
    rules = dict(agent.knowledge.rules)
    assert rules
    seen = agent.belief.rows()
    start = world.reset()
    agent.start(start)
    assert agent.knowledge.rules.keys() == rules.keys()
    top, left = start.origin
    for r, line in enumerate(agent.belief.rows()):
        for c, glyph in enumerate(line):
            inside = 0 <= r - top < len(start.window) and 0 <= c - left < len(start.window[0])
            if inside and start.window[r - top][c - left] != ".":
                assert glyph == start.window[r - top][c - left]
            elif recall:
                assert glyph == seen[r][c] or seen[r][c] == "@"
            else:
                assert glyph == "."
    known = sum(glyph != "." for line in agent.belief.rows() for glyph in line)
    in_view = sum(glyph != "." for line in start.window for glyph in line)
    assert known > in_view if recall else known == in_view


@pytest.mark.parametrize("unstick", [True, False])
def test_a_step_that_only_shows_new_cells_leaves_no_rule_out_at_random(unstick):
    """A MiniGrid move into a wall turns the agent, which then sees cells it had not seen, and
    a new episode opens on a view of cells not seen: the map changed nowhere it had known,
    yet the agent was not stuck. With ``sights_unstick`` no rule is left out at random after
    such a step (after a step that changed nothing and showed nothing, rules still are);
    without it, rules are left out after them too, and the agent walks into walls it knows
    to try a rule it has already seen fail there."""
    world = MiniGridWorld("MiniGrid-MultiRoom-N2-S4-v0")
    agent = NaceAgent(world.spec, AgentConfig(sights_unstick=unstick), seed=1)
    stepper = AgentRun(world, agent, seed=1)
    shown = shown_left_out = stuck_left_out = 0
    for _ in range(300):
        stepper.next_decision()
        last = agent.last_step
        if last.nothing_happened and last.showed_new:
            shown += 1
            shown_left_out += agent.knowledge.left_out
        elif last.nothing_happened:
            stuck_left_out += agent.knowledge.left_out
        stepper.step()
    assert shown >= 15
    assert (shown_left_out == 0) is unstick, shown_left_out
    assert stuck_left_out > 0


def test_going_where_the_most_comes_into_view_finds_the_goal_in_four_rooms_sooner():
    """``curious_sights``: MiniGrid's view lies ahead of the agent, so of the ways to cells
    not seen yet that are about as short, one that ends facing open, unseen space shows far
    more than one that ends facing a wall. FourRooms, seeds 2 and 3, 1,000 timesteps each:
    the mean episode reward of the second half, over both, is higher with it (0.710 against
    0.639 when this was written)."""
    def figure(sights: bool) -> float:
        settings = EvalSettings("minigrid:MiniGrid-FourRooms-v0", runs=1,
                                config=AgentConfig(curious_sights=sights))
        return sum(run_figure(evaluate_run(replace(settings, seed=seed), 1))
                   for seed in (2, 3)) / 2
    assert figure(True) > figure(False) + 0.04


def test_unknown_object_types_and_colours_get_a_fallback_glyph():
    assert glyph_of(42, 0, 0) == "?"
    assert glyph_of(5, 17, 0) == "?"  # a key of a colour MiniGrid does not have
    assert glyph_of(4, 4, 2) == "Y" and glyph_of(4, 4, 1) == "+" and glyph_of(4, 4, 0) == "/"
    assert glyph_of(0, 0, 0) == "."


def test_an_unknown_environment_id_names_close_ones():
    with pytest.raises(TargetError, match="MiniGrid-Empty-8x8-v0"):
        MiniGridWorld("MiniGrid-Emty-8x8-v0")


def test_the_agent_learns_doorkey_within_a_few_hundred_timesteps():
    settings = EvalSettings("minigrid:MiniGrid-DoorKey-5x5-v0", timesteps=300, runs=1, seed=2)
    outcome = evaluate_run(settings, 1)
    assert outcome.first_success is not None and outcome.first_success < 100
    assert len(outcome.episodes) >= 8
    assert run_figure(outcome) > 0.9
    late = [e for e in outcome.episodes if e.timestep > 150]
    assert all(e.reward > 0.85 for e in late)


def test_a_locked_door_opens_only_with_the_key_of_its_colour():
    from minigrid.core.world_object import Key
    world = MiniGridWorld("MiniGrid-DoorKey-5x5-v0")
    world.reset(1)
    door = find(world, "Y")
    world.core.carrying = Key("red")
    place(world, door[0], door[1] - 1, "right")
    observation = world.step("right")
    assert observation.timesteps == 1 and observation.agent == (door[0], door[1] - 1)
    assert world.full_grid()[door[0]][door[1]] == "Y" and not observation.events
    world.core.carrying = Key("yellow")
    observation = world.step("right")
    assert observation.timesteps == 2 and observation.agent == door
    assert "opened the yellow door" in observation.events


def test_a_closed_unlocked_door_opens_without_a_key():
    world = MiniGridWorld("MiniGrid-DoorKey-5x5-v0")
    world.reset(1)
    door = find(world, "Y")
    cell = world.core.grid.get(door[1], door[0])
    cell.is_locked = False
    place(world, door[0], door[1] - 1, "right")
    assert world.full_grid()[door[0]][door[1]] == "+"
    observation = world.step("right")
    assert observation.timesteps == 2 and observation.agent == door
    assert world.full_grid()[door[0]][door[1]] == "/"


def _strange_ball():
    from minigrid.core.world_object import Ball

    class Strange(Ball):
        def encode(self):
            return (42, 9, 7)  # an object type and colour MiniGrid does not have
    return Strange("red")


def test_an_unknown_object_is_the_fallback_glyph_in_the_view_and_in_the_hands():
    from nace_cli.adapters.minigrid import UNKNOWN_TYPE, carried_name
    world = MiniGridWorld("MiniGrid-Empty-5x5-v0")
    world.reset(0)
    world.core.grid.set(3, 1, _strange_ball())  # x 3, y 1: two cells right of the agent
    observation = place(world, 1, 1, "right")
    top, left = observation.origin
    assert observation.window[1 - top][3 - left] == UNKNOWN_TYPE
    world.core.carrying = _strange_ball()
    observation = world.step("down")  # an unknown object is not picked up: set in its hands
    assert observation.values[1] == 1 + CARRIED.index(UNKNOWN_TYPE)
    assert carried_name(observation.values[1]) == "unknown object"
    assert carried_name(len(CARRIED) + 5) == "unknown object" and carried_name(-3) == \
        "unknown object"


def test_unknown_door_states_and_colours_are_the_fallback_glyph():
    from nace_cli.adapters.minigrid import colour_name
    assert glyph_of(4, 4, 3) == "?" and glyph_of(4, 99, 2) == "?"
    assert colour_name(99) == "unknown-coloured" and colour_name(4) == "yellow"


def test_what_minigrid_prints_and_warns_stays_off_stdout(capsys):
    import warnings
    world = MiniGridWorld("MiniGrid-Empty-5x5-v0")
    world.reset(0)
    real_step = world.env.step

    def chatty_step(action):
        print("Sampling rejected: unreachable object")
        warnings.warn("gymnasium: this is deprecated", DeprecationWarning)
        return real_step(action)
    world.env.step = chatty_step
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning that got out would raise here
        world.step("right")
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "Sampling rejected" in captured.err


def test_auto_offers_drop_only_where_more_than_one_thing_can_be_carried():
    assert MiniGridWorld("MiniGrid-DoorKey-6x6-v0").spec.actions == ("left", "right", "up",
                                                                      "down")
    corridor = MiniGridWorld("MiniGrid-KeyCorridorS3R1-v0")
    assert corridor.action_mode == "moves+drop"
    assert corridor.spec.actions[4:] == ("drop-left", "drop-right", "drop-up", "drop-down")
    assert len(MiniGridWorld("MiniGrid-DoorKey-6x6-v0", actions="explicit").spec.actions) == 16
    with pytest.raises(TargetError, match="no action mode 'jump'"):
        MiniGridWorld("MiniGrid-DoorKey-6x6-v0", actions="jump")


def test_an_environment_that_takes_only_turns_and_forward_gets_only_moves():
    # Dynamic-Obstacles takes 3 actions; MiniGrid does pick up, drop or toggle as a left turn
    world = MiniGridWorld("MiniGrid-Dynamic-Obstacles-6x6-v0")
    assert world.action_mode == "moves" and world.spec.actions == ("left", "right", "up",
                                                                    "down")
    with pytest.raises(TargetError, match="needs drop, which .* does not take"):
        MiniGridWorld("MiniGrid-Dynamic-Obstacles-6x6-v0", actions="moves+drop")
    world.reset(0)
    ball = find(world, "o")
    row, col = ball
    for dr, dc, way in ((0, -1, "right"), (0, 1, "left"), (-1, 0, "down"), (1, 0, "up")):
        if world.full_grid()[row + dr][col + dc] == " ":
            break
    else:
        pytest.fail("no free cell beside the ball")
    place(world, row + dr, col + dc, way)
    # facing the ball: a move toward it is a forward into it, never a pick up
    world.core.max_steps = 100
    observation = world.step(way)
    assert observation.timesteps == 1 and observation.values[1] == 0


def test_a_penalty_minigrid_pays_costs_a_point_and_ends_the_episode():
    world = MiniGridWorld("MiniGrid-Dynamic-Obstacles-6x6-v0")
    world.reset(0)
    place(world, 1, 1, "up")
    observation = world.step("up")  # forward into the wall above: a collision
    assert observation.reward == -1 and observation.values[0] == -1
    assert observation.episode_end and observation.payoff == -1.0
    assert "penalised" in observation.events


def test_drop_puts_the_carried_object_down_where_the_agent_faces_and_only_on_free_floor():
    world = MiniGridWorld("MiniGrid-DoorKey-5x5-v0", actions="moves+drop")
    world.reset(1)
    key = find(world, "y")
    place(world, key[0] - 1, key[1], "right")
    world.step("down")  # walks into the key: carries it, stands where it lay
    assert world._carrying() == 1 + CARRIED.index("y")
    wall = next(m for m, (dr, dc) in (("left", (0, -1)), ("up", (-1, 0)), ("down", (1, 0)))
                if world.full_grid()[key[0] + dr][key[1] + dc] == "#")
    observation = world.step(f"drop-{wall}")  # onto a wall: nothing happens
    assert observation.values[1] == 1 + CARRIED.index("y") and not observation.events
    assert observation.agent == key
    observation = world.step("drop-up")  # onto the free cell it came from
    assert observation.timesteps == 2  # a turn from facing left or down to up, then drop
    assert observation.values[1] == 0 and "put down yellow key" in observation.events
    assert observation.agent == key and world.full_grid()[key[0] - 1][key[1]] == "y"


def test_in_the_explicit_mode_a_move_only_moves_and_each_verb_is_its_own_action():
    world = MiniGridWorld("MiniGrid-DoorKey-5x5-v0", actions="explicit")
    world.reset(1)
    key = find(world, "y")
    place(world, key[0] - 1, key[1], "down")
    observation = world.step("down")  # blocked by the key, which stays where it is
    assert observation.timesteps == 1 and observation.values[1] == 0
    assert observation.agent == (key[0] - 1, key[1])
    observation = world.step("pickup-down")
    assert observation.timesteps == 1 and "picked up yellow key" in observation.events
    assert world.full_grid()[key[0]][key[1]] == " "
    door = find(world, "Y")
    place(world, door[0], door[1] - 1, "right")
    observation = world.step("toggle-right")
    assert "opened the yellow door" in observation.events and observation.agent == (
        door[0], door[1] - 1)


def test_the_agent_learns_to_put_the_key_down_to_carry_the_ball():
    """KeyCorridorS3R1 pays for picking up the ball behind a locked door, which the agent's
    hands, holding the key that opened it, cannot do: it has to learn to put the key down."""
    settings = EvalSettings("minigrid:MiniGrid-KeyCorridorS3R1-v0", timesteps=1000, runs=1,
                            seed=101)
    outcome = evaluate_run(settings, 1)
    assert run_figure(outcome) > 0.85
    without = EvalSettings(settings.target, 1000, 1, 101, actions="moves")
    assert run_figure(evaluate_run(without, 1)) == 0.0  # without drop it never can


def test_of_equally_short_ways_the_agent_learns_to_take_the_one_with_fewer_turns():
    """A MiniGrid turn costs a timestep, a move the agent's way none extra: an agent that
    prefers the cheaper of equally short plans finishes more episodes in the same budget
    (each episode from an empty map: a recalled one holds the goal from the first step; and
    without ``curious_sights``, which takes some curious plans longer than the shortest: with
    it the cheap agent gets 0.937 here, the plain one 0.933)."""
    def run(cheap_ties: bool):
        settings = EvalSettings("minigrid:MiniGrid-Empty-8x8-v0", timesteps=1000, runs=1,
                                seed=1, config=AgentConfig(cheap_ties=cheap_ties,
                                                           recall_layouts=False,
                                                           curious_sights=False))
        return evaluate_run(settings, 1)
    cheap, plain = run(True), run(False)
    assert len(cheap.episodes) > len(plain.episodes)
    assert run_figure(cheap) > 0.945 > run_figure(plain)  # 0.947 and 0.940


def test_a_key_of_a_colour_never_carried_does_not_leave_the_agent_unable_to_move_with_it():
    """UnlockPickup's key has a colour of its own in each episode. In run 2's eleventh
    episode the agent carried a yellow key for the first time and had no rule for moving with
    it, so no plan could take a step with it: it put the key down and walked round the room
    until the episode's time ran out. Foreseeing moves under a new load by those under
    another, unsure (``borrowed_loads``), it goes and tries them, and finishes its episodes."""
    def run(borrowed: bool):
        settings = EvalSettings("minigrid:MiniGrid-UnlockPickup-v0", timesteps=1000, runs=1,
                                seed=2, config=AgentConfig(borrowed_loads=borrowed))
        return evaluate_run(settings, 1)
    borrowed, without = run(True), run(False)
    assert run_figure(borrowed) > 0.9 > 0.8 > run_figure(without)
    assert max(e.length for e in without.episodes) >= 250  # one episode timed out
    assert max(e.length for e in borrowed.episodes) < 250


@pytest.mark.parametrize("fresh", [True, False])
def test_a_move_ends_with_its_turn_where_the_way_filled_while_the_agent_turned(fresh):
    """On Dynamic-Obstacles an obstacle can walk into the cell a move goes into while the
    agent turns toward it, and MiniGrid penalises the step forward into it. The step was
    chosen on what the agent saw before it turned: with ``fresh_steps`` the move ends with
    the turn, and the agent is shown what came into its way. (Here the room's own obstacles
    are taken out and a ball is put into the way during the turn, so that it happens for
    sure.)"""
    from minigrid.core.world_object import Ball

    world = MiniGridWorld("MiniGrid-Dynamic-Obstacles-5x5-v0", fresh_steps=fresh)
    world.reset(0)
    for obstacle in world.core.obstacles:
        world.core.grid.set(*obstacle.cur_pos, None)
    world.core.obstacles = []
    place(world, 1, 1, "up")
    real_step = world.env.step

    def step(action):
        outcome = real_step(action)
        if world.core.step_count == 1:  # the turn toward the right, seen with the ball
            world.core.grid.set(2, 1, Ball())
            return (world.core.gen_obs(), *outcome[1:])
        return outcome

    world.env.step = step
    world.core.step_count = 0
    observation = world.step("right")
    assert world.core.agent_dir == HEADING["right"] and observation.agent == (1, 1)
    assert observation.window[1 - observation.origin[0]][2 - observation.origin[1]] == "o"
    # without it the agent steps forward into the ball, a collision that ends the episode
    assert observation.timesteps == (1 if fresh else 2)
    assert (observation.reward, observation.episode_end) == ((0, False) if fresh else (-1, True))
    assert ("the way changed while turning" in observation.events) is fresh


@pytest.mark.parametrize("unseen", [True, False])
def test_a_move_toward_a_cell_not_seen_yet_ends_with_its_turns(unseen):
    """An episode begins without the cell behind the agent in view. A move toward it was
    chosen without knowing what is there: with ``unseen_steps`` it ends with the turns,
    which show the cell (a wall here), and the agent chooses again; a second move that way,
    toward a cell seen now, steps forward (into the wall)."""
    world = MiniGridWorld("MiniGrid-Empty-8x8-v0", unseen_steps=unseen)
    first = world.reset(0)
    place(world, 1, 1, "right")
    assert first.agent == (1, 1)
    looked = world.step("left")
    assert world.core.agent_dir == HEADING["left"] and looked.agent == (1, 1)
    assert looked.window[1 - looked.origin[0]][0 - looked.origin[1]] == "#"
    assert looked.timesteps == (2 if unseen else 3)
    assert ("turned to see the way" in looked.events) is unseen
    again = world.step("left")
    assert (again.agent, again.timesteps, again.events) == ((1, 1), 1, ())
    # a move toward a cell in view turns and steps as before
    down = world.step("down")
    assert (down.agent, down.timesteps) == ((2, 1), 2)


def test_turning_to_see_finds_the_way_through_the_rooms_sooner():
    """MultiRoom-N2-S4 pays 0.0225 less for each timestep of an episode, and every episode
    opens on a new layout with the cell behind the agent unseen. Ending a move toward an
    unseen cell with its turns saves the step into it where the turns showed it is not worth
    taking: the episodes of the second half of 1,000 timesteps pay more (seed 1: 0.799
    against 0.775; every run of seeds 1 to 30 gained when this was written)."""
    def figure(switch: str) -> float:
        settings = EvalSettings(f"minigrid:MiniGrid-MultiRoom-N2-S4-v0{switch}", runs=1, seed=1)
        return run_figure(evaluate_run(settings, 1))
    assert figure("") > 0.79 > 0.78 > figure(":unseen_steps=0")


def test_a_minigrid_target_sets_the_adapters_switches_or_says_which_it_has():
    from nace_cli.targets import open_target

    plain = open_target("minigrid:MiniGrid-Empty-8x8-v0").env
    assert (plain.fresh_steps, plain.unseen_steps) == (True, True)
    both = open_target("minigrid:MiniGrid-Empty-8x8-v0:fresh_steps=0, unseen-steps=0").env
    assert (both.fresh_steps, both.unseen_steps) == (False, False)
    with pytest.raises(TargetError, match="no adapter switch 'unseen'.*fresh_steps"):
        open_target("minigrid:MiniGrid-Empty-8x8-v0:unseen=0")
    with pytest.raises(TargetError, match="'unseen_steps=no' is not unseen_steps=0"):
        open_target("minigrid:MiniGrid-Empty-8x8-v0:unseen_steps=no")


def test_moves_toward_seen_cells_step_as_before_and_an_episode_forgets_what_it_saw():
    """Each episode begins seeing nothing: the cell behind a reset is unseen again."""
    world = MiniGridWorld("MiniGrid-Empty-8x8-v0")
    world.reset(0)
    assert world.step("left").timesteps == 2
    world.reset(0)
    assert world.step("left").timesteps == 2
    world.reset(0)
    assert world.step("right").timesteps == 1   # facing it: no turn, a step forward


def test_where_nothing_moves_a_move_that_turns_always_steps():
    """Without anything moving by itself the cell ahead cannot change during a turn:
    ``fresh_steps`` changes no step of a run on a static environment."""
    actions = ("down", "right", "up", "left", "left", "down", "right", "right")
    cells = []
    for fresh in (True, False):
        world = MiniGridWorld("MiniGrid-Empty-8x8-v0", fresh_steps=fresh)
        world.reset(0)
        cells.append([(world.step(action).agent, world.steps) for action in actions])
    assert cells[0] == cells[1]
    assert len({cell for cell, _ in cells[0]}) > 3


@pytest.mark.parametrize("env_id, carries", [
    ("MiniGrid-LavaGapS7-v0", False), ("MiniGrid-KeyCorridorS3R1-v0", True),
    ("MiniGrid-MultiRoom-N2-S4-v0", False), ("MiniGrid-UnlockPickup-v0", True),
    ("MiniGrid-FourRooms-v0", False), ("MiniGrid-Dynamic-Obstacles-6x6-v0", False),
    ("MiniGrid-ObstructedMaze-1Dlhb-v0", True)])
def test_the_view_worked_out_from_the_grid_is_minigrids_own(env_id, carries):
    """The adapter's own view (walls and closed doors hiding what lies behind them, the
    object carried in the agent's place, the world's edge seen as wall) is MiniGrid's
    observation image, place by place, after every MiniGrid action of random episodes that
    pick up, drop and open things."""
    import numpy as np
    from minigrid.minigrid_env import MiniGridEnv

    from nace_cli.adapters.minigrid import view_of

    world = MiniGridWorld(env_id)
    assert world.own_view
    core, rng = world.core, np.random.default_rng(5)
    hidden = carrying = 0
    for episode in range(3):
        world.reset(episode)
        for _ in range(150):
            image = MiniGridEnv.gen_obs(core)["image"]
            size = image.shape[0]
            theirs = [tuple(cell) for cell in image.reshape(size * size, -1).tolist()]
            ours = view_of(core, world._outside)
            assert ours == theirs, (env_id, episode, core.agent_pos, core.agent_dir)
            hidden += sum(1 for cell in ours if cell[0] == 0)
            carrying += core.carrying is not None
            _, _, terminated, truncated, _ = world.env.step(int(rng.integers(world.offered)))
            if terminated or truncated:
                world.reset(episode + 10)
    # the episodes held things where there are any, and saw hidden places wherever MiniGrid
    # hides any (not Dynamic-Obstacles, which sees through walls)
    assert (carrying > 0) == carries
    assert (hidden > 0) == (not core.see_through_walls)


@pytest.mark.parametrize("env_id", ["MiniGrid-KeyCorridorS3R1-v0", "MiniGrid-LavaGapS7-v0"])
def test_an_environment_seen_through_minigrids_own_images_gives_the_same_observations(env_id):
    """Where an environment makes its view its own way, the adapter reads MiniGrid's
    observation images instead: both ways give the same observations, step by step."""
    import numpy as np

    own, images = MiniGridWorld(env_id), MiniGridWorld(env_id)
    del images.core.gen_obs  # MiniGrid's own, making an image after every action
    images.own_view = False
    rng = np.random.default_rng(3)
    for episode in range(4):
        assert own.reset(episode) == images.reset(episode)
        for _ in range(60):
            action = own.actions[int(rng.integers(len(own.actions)))]
            ours, theirs = own.step(action), images.step(action)
            assert ours == theirs
            if ours.episode_end:
                break
    assert own.core.gen_obs()["image"] is None and images.core.gen_obs()["image"] is not None


def test_stay_turns_the_agent_where_it_stands_in_one_timestep():
    """``+stay`` adds an action that moves nothing: a quarter turn clockwise, one MiniGrid
    timestep, after which the agent stands where it stood and sees what the turn shows."""
    plain = MiniGridWorld("MiniGrid-Empty-8x8-v0")
    world = MiniGridWorld("MiniGrid-Empty-8x8-v0", actions="moves+stay")
    assert "stay" not in plain.actions and world.actions == plain.actions + ("stay",)
    assert world.mode_name() == "moves+stay" and plain.mode_name() == "moves"
    before = world.reset(1)
    heading = int(world.core.agent_dir)
    after = world.step("stay")
    assert after.agent == before.agent and after.timesteps == 1 and after.reward == 0
    assert int(world.core.agent_dir) == (heading + 1) % 4
    assert after.window != before.window  # the view turned with the agent
    with pytest.raises(TargetError, match="moves"):
        MiniGridWorld("MiniGrid-Dynamic-Obstacles-6x6-v0", actions="explicit+stay")


def test_a_move_that_ends_with_its_turns_says_it_was_not_finished():
    """A move toward a cell not shown yet this episode turns the agent and ends there: the
    observation says the action was done only in part. A move into a cell seen is done whole."""
    world = MiniGridWorld("MiniGrid-Empty-8x8-v0")
    start = world.reset(1)
    heading = int(world.core.agent_dir)
    back = next(move for move, number in HEADING.items() if number == (heading + 2) % 4)
    ahead = next(move for move, number in HEADING.items() if number == heading)
    turned = world.step(back)  # the cell behind was never shown: the move only turns
    assert turned.unfinished and turned.timesteps == 2 and turned.agent == start.agent
    assert "turned to see the way" in turned.events
    whole = world.step(ahead)  # the way it first faced, seen: it turns about and steps
    assert not whole.unfinished and whole.timesteps == 3 and whole.agent != start.agent
