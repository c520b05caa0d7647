"""Learning under action noise (docs/agent.md, "Under action noise"): slips explained by
another action, rival evidence and doubt of rules confirmed too seldom once slips are seen,
and the agent's cell learned from its own line only."""

from __future__ import annotations

import dataclasses
from typing import Optional

import pytest

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.agent.hypothesizer import Knowledge
from nace_cli.agent.rules import Evidence, Rule
from nace_cli.agent.state import Belief, Codebook
from nace_cli.runner import AgentRun, prepare, run
from nace_cli.world import resolve_level
from nace_cli.world.env import Observation
from nace_cli.world.level import parse_level
from nace_cli.world.simulator import GridWorld

from test_mechanisms import predictor_and_start, seen

OPEN_FIELD = """\
name: field
map:
oooooooooo
o        o
o        o
o   x    o
o        o
o        o
oooooooooo
"""


def field() -> GridWorld:
    return GridWorld(parse_level(OPEN_FIELD))


class Slipping:
    """An environment that does ``instead`` when told ``asked``, on the steps listed."""

    def __init__(self, env: GridWorld, asked: str, instead: str, steps: set[int]) -> None:
        self.env, self.asked, self.instead, self.steps = env, asked, instead, steps
        self.spec = env.spec
        self.count = 0

    def reset(self, seed: Optional[int] = None) -> Observation:
        return self.env.reset(seed)

    def step(self, action: str) -> Observation:
        self.count += 1
        if self.count in self.steps and action == self.asked:
            action = self.instead
        return self.env.step(action)


def moved_left_on(rule: Rule) -> bool:
    """Whether the rule says that moving right brings the agent into the cell on its left."""
    return rule.action == "right" and rule.result == "x" and (0, 1, "x") in rule.conditions


def walk(config: AgentConfig, slip_at: set[int]) -> tuple[NaceAgent, list[Optional[str]]]:
    """Twelve steps on the open field, asking for right, left, up and down in turn; on the
    steps in ``slip_at`` the world moves the agent left where it was asked to go right."""
    env = Slipping(field(), "right", "left", slip_at)
    agent = NaceAgent(env.spec, config, seed=1)
    stepper = AgentRun(env, agent, seed=1)
    slipped = []
    for number in range(12):
        stepper.step(("right", "left", "up", "down")[number % 4])
        slipped.append(agent.slipped)
    return agent, slipped


def test_a_step_that_went_as_another_action_would_is_a_slip_and_teaches_nothing():
    agent, slipped = walk(AgentConfig(), slip_at={9})
    assert slipped[8] == "left"
    assert [s for s in slipped if s is not None] == ["left"]
    assert not any(moved_left_on(rule) for rule in agent.knowledge.rules)


def test_without_explaining_slips_the_slip_becomes_a_rule():
    agent, slipped = walk(AgentConfig(explain_slips=False), slip_at={9})
    assert slipped == [None] * 12
    assert any(moved_left_on(rule) for rule in agent.knowledge.rules)


FOOD_FIELD = OPEN_FIELD.replace("o   x    o", "of  x    o")


def food_on_the_left_pays(rule: Rule, action: str) -> bool:
    """Whether the rule says that ``action`` pays where food lies left of the agent."""
    columns = {value: dc for dr, dc, value in rule.conditions if dr == 0}
    return rule.action == action and rule.reward > 0 and \
        columns.get("f", 0) < columns.get("x", 0)


@pytest.mark.parametrize("by_moves", [True, False])
def test_a_slip_no_rule_foresaw_is_known_by_how_it_moved_the_agent(by_moves):
    """The second slip takes the agent left onto food it has never eaten: no rule foresaw
    the reward, but it moved the agent as 'left' always has, which 'right' never did (the
    way 'right' is named after is left out of it: ``off_line_slips`` would know it by that)."""
    env = Slipping(GridWorld(parse_level(FOOD_FIELD)), "right", "left", {9, 13})
    agent = NaceAgent(env.spec, AgentConfig(slips_by_moves=by_moves, off_line_slips=False),
                      seed=1)
    stepper = AgentRun(env, agent, seed=1)
    slipped = []
    for number in range(13):
        stepper.step(("right", "left", "up", "down")[number % 4])
        slipped.append(agent.slipped)
    assert stepper.finish().score == 1
    assert slipped[8] == "left"
    assert slipped[12] == ("left" if by_moves else None)
    assert any(food_on_the_left_pays(rule, "right")
               for rule in agent.knowledge.rules) is not by_moves


def test_a_deterministic_world_shows_no_slips_and_needs_one_confirmation():
    agent, slipped = walk(AgentConfig(), slip_at=set())
    assert slipped == [None] * 12
    assert agent.confirmations_needed() == 1


def test_once_slips_are_seen_a_rule_must_come_true_more_than_once():
    env = GridWorld(parse_level(OPEN_FIELD), slippery=0.3)
    agent = NaceAgent(env.spec, AgentConfig(), seed=3)
    AgentRun(env, agent, seed=3).run(150)
    assert agent._slips > 0
    assert agent.confirmations_needed() >= 2
    assert NaceAgent(env.spec, AgentConfig(doubt_under_noise=False)).confirmations_needed() == 1


def test_a_prediction_by_a_rule_in_doubt_is_unsure():
    belief = Belief((3, 5), Codebook())
    seen(belief, """
        ooooo
        o x o
        ooooo""", (1, 2))
    enters = Rule("right", (), ((0, -1, "x"), (0, 0, " ")), "x", 0, ())
    leaves = Rule("right", (), ((0, 0, "x"), (0, 1, " ")), " ", 0, ())
    for doubtful, certainty in ((None, 1.0), ({enters: 0.75}, 0.75)):
        predictor, start = predictor_and_start(belief, [(enters, 0.75), (leaves, 0.75)], "x",
                                               doubtful=doubtful)
        assert predictor.predict(start.cells, start.anchors, (), "right").certainty == certainty


def test_a_new_rule_starts_with_its_rivals_confirmations_against_it():
    moves = Rule("right", (), ((0, -1, "x"), (0, 0, " ")), "x", 0, ())
    stays = dataclasses.replace(moves, result=" ")
    config = AgentConfig()
    for counted, used in ((True, moves), (False, stays)):
        knowledge = Knowledge()
        knowledge.rules[moves] = Evidence(2, 1)  # two steps right, and one slip against it
        knowledge.add(stays, rivals_count=counted)
        assert knowledge.rules[stays] == (Evidence(1, 2) if counted else Evidence(1, 0))
        assert [rule for rule, _ in knowledge.usable(config, None, False)] == [used]


def test_empty_16x16_is_solved_with_one_action_in_five_replaced():
    """The paper's agent fails here in every episode (Appendix A); this one gets within a few
    percent of the noise-free figure in each of these runs."""
    pytest.importorskip("minigrid")
    from nace_cli.study.evaluation import EvalSettings, evaluate, summarise
    settings = EvalSettings("minigrid:MiniGrid-Empty-16x16-v0", timesteps=1000, runs=3, seed=1,
                            slippery=0.2)
    summary = summarise(settings, evaluate(settings, jobs=2), 0.0)
    assert min(summary.per_run) >= 0.9


def test_a_slip_in_front_of_the_goal_does_not_teach_that_the_goal_goes_nowhere():
    """Seed 1 at 0.1: a step down onto the goal slipped into the wall and left the agent where
    it was. Learned from, it made 'down onto the goal keeps the agent' (with a wall behind
    the goal), which beat the rules that the goal pays: the run scored 0. Taken for a slip
    (``still_slips``), it does not."""
    pytest.importorskip("minigrid")
    from nace_cli.study.evaluation import EvalSettings, evaluate, summarise
    settings = EvalSettings("minigrid:MiniGrid-Empty-16x16-v0", timesteps=1000, runs=1, seed=1,
                            slippery=0.1)
    summary = summarise(settings, evaluate(settings, jobs=1), 0.0)
    assert summary.per_run[0] >= 0.9


def test_run_counts_the_slips_it_took_and_a_world_without_noise_has_none(nace):
    import json
    figures = {}
    for slippery in ("0", "0.3"):
        result = nace("run", "food", "--steps", "150", "--seed", "2", "--slippery", slippery,
                      "--json", "--no-save")
        assert result.exit_code == 0, result.output
        figures[slippery] = json.loads(result.stdout.strip())
    assert figures["0"]["slips"] == 0
    assert figures["0.3"]["slips"] > 5
    without = nace("run", "food", "--steps", "150", "--seed", "2", "--slippery", "0.3",
                   "--json", "--no-save", "--no-explain-slips")
    assert json.loads(without.stdout.strip())["slips"] == 0


def leaves_with_floor_behind(rule: Rule) -> bool:
    """Whether the rule says that moving right empties the agent's cell because the floor
    lies behind it (on its left), a precondition off the agent's line of movement."""
    return rule.action == "right" and rule.result == " " and \
        (0, 0, "x") in rule.conditions and (0, -1, " ") in rule.conditions


@pytest.mark.parametrize("own_line_only", [True, False])
def test_a_slip_backwards_teaches_nothing_about_the_agents_cell_from_behind_it(own_line_only):
    config = AgentConfig(explain_slips=False, own_line_only=own_line_only)
    agent, _ = walk(config, slip_at={9})
    assert any(leaves_with_floor_behind(rule) for rule in agent.knowledge.rules) \
        is not own_line_only


@pytest.mark.parametrize("off_line", [True, False])
def test_a_slip_on_the_very_first_step_is_known_by_the_way_it_went(off_line):
    """Asked to go right on its first step, the agent goes left. No rule exists yet that
    could foresee either, but the move went the way 'left' is named after: with
    ``off_line_slips`` that is a slip, counted, and learned from as a step left; without it,
    the agent learns that moving right brings it into the cell on its left. Later moves,
    each going its own way, are no slips either way."""
    env = Slipping(field(), "right", "left", {1})
    agent = NaceAgent(env.spec, AgentConfig(off_line_slips=off_line), seed=1)
    stepper = AgentRun(env, agent, seed=1)
    stepper.step("right")
    assert agent.slipped == ("left" if off_line else None)
    assert agent._slips == (1 if off_line else 0)
    rules = agent.knowledge.rules
    assert any(moved_left_on(rule) for rule in rules) is not off_line
    assert any(rule.action == "left" and rule.result == "x" and (0, 1, "x") in rule.conditions
               for rule in rules) is off_line
    for action in ["right", "left", "up", "down"] * 2:
        stepper.step(action)
        assert agent.slipped is None


def cup_placements(config: AgentConfig, seed: int) -> int:
    """How often the agent puts the cup on the table in 300 steps at slippery 0.1."""
    env, agent = prepare(resolve_level("cup-on-table"), config, seed, slippery=0.1)
    return run(env, agent, 300, seed).objectives


def test_a_first_step_slip_does_not_keep_the_cup_off_the_table():
    """cup-on-table at slippery 0.1, seed 3: the first step slips, before any rule exists.
    Learned from, it leaves "the floor below: the agent's cell becomes floor", which beats the
    cup's swap on its evidence, and the agent never places the cup; known as a slip, it does."""
    assert cup_placements(AgentConfig(), 3) >= 4
    assert cup_placements(AgentConfig(off_line_slips=False), 3) == 0


def test_a_slip_beside_the_edge_of_the_map_is_checked_without_error():
    """sokoban-puzzle at 0.3, seed 1: a prediction that changes a cell outside the map."""
    from nace_cli.world.level import resolve_level
    env = GridWorld(resolve_level("sokoban-puzzle"), slippery=0.3)
    agent = NaceAgent(env.spec, AgentConfig(), seed=1)
    stepper = AgentRun(env, agent, seed=1)
    stepper.run(300)
    assert stepper.result.steps == 300 and stepper.result.slips > 0


@pytest.mark.parametrize("as_done", [True, False])
def test_a_slip_is_learned_from_as_the_action_it_went_as(as_done):
    """The second slip takes the agent left onto food, where it was asked to go right: with
    ``slips_as_done`` the agent learns that going left onto food pays, as the world went left;
    without it, the one meal teaches nothing. Either way it learns nothing of going right."""
    env = Slipping(GridWorld(parse_level(FOOD_FIELD)), "right", "left", {9, 13})
    agent = NaceAgent(env.spec, AgentConfig(slips_as_done=as_done), seed=1)
    stepper = AgentRun(env, agent, seed=1)
    for number in range(13):
        stepper.step(("right", "left", "up", "down")[number % 4])
    assert stepper.finish().score == 1
    assert agent.slipped == "left"
    rules = agent.knowledge.rules
    assert any(food_on_the_left_pays(rule, "left") for rule in rules) is as_done
    assert not any(food_on_the_left_pays(rule, "right") for rule in rules)


def moves_down(rule: Rule) -> bool:
    """Whether the rule says that moving down brings the agent into the floor below it."""
    return rule.action == "down" and rule.result == "x" and \
        set(rule.conditions) == {(-1, 0, "x"), (0, 0, " ")}


@pytest.mark.parametrize("still", [True, False])
def test_a_step_into_the_wall_instead_of_a_certain_move_is_a_slip(still):
    """Once a slip has been seen (step 9), the agent at the top wall asks to go down, a move
    it is sure of, and the world goes up into the wall: nothing changes, as the rules for up
    foresee for certain there. That is a slip, and it counts nothing against moving down."""
    env = Slipping(Slipping(field(), "right", "left", {9}), "down", "up", {19})
    env.spec = field().spec
    agent = NaceAgent(env.spec, AgentConfig(still_slips=still), seed=1)
    stepper = AgentRun(env, agent, seed=1)
    slipped = []
    for action in ["right", "left", "up", "down"] * 3 + ["up"] * 6 + ["down"]:
        stepper.step(action)
        slipped.append(agent.slipped)
    assert slipped[8] == "left"
    assert slipped[18] == ("up" if still else None)
    [move] = [rule for rule in agent.knowledge.rules if moves_down(rule)]
    assert agent.knowledge.rules[move].negative == (0 if still else 1)


@pytest.mark.parametrize("vouched", [True, False])
def test_a_move_that_went_its_own_way_is_relied_on_at_once_under_noise(vouched):
    """The first step slips (asked right, the agent goes left), so the world is known to slip
    and a rule needs more than one confirmation to be relied on. The agent then moves up once.
    That move went the way 'up' is named after, so no slip made it: with ``vouched_moves`` the
    rules it made foresee the next move up for certain; without, they are still in doubt."""
    env = Slipping(field(), "right", "left", {1})
    agent = NaceAgent(env.spec, AgentConfig(vouched_moves=vouched), seed=1)
    stepper = AgentRun(env, agent, seed=1)
    stepper.step("right")
    assert agent.slipped == "left" and agent.confirmations_needed() > 1
    stepper.step("up")
    assert agent.slipped is None
    predictor, start = agent.model()
    ahead = predictor.predict(start.cells, start.anchors, start.inventory, "up")
    assert ahead is not None
    assert (ahead.certainty == 1.0) is vouched


@pytest.mark.parametrize("vouched", [True, False])
def test_a_bump_no_slip_could_have_made_is_relied_on_at_once_under_noise(vouched):
    """The first step slips, so a rule needs more than one confirmation to be relied on. The
    agent learns to move every way in the open, then bumps into the top wall: any other move
    would have moved it, as rules that match there in full foresee, so no slip made the bump.
    With ``vouched_outcomes`` the rule the bump made foresees the next one for certain;
    without, it is still in doubt."""
    env = Slipping(field(), "right", "left", {1})
    agent = NaceAgent(env.spec, AgentConfig(vouched_outcomes=vouched), seed=1)
    stepper = AgentRun(env, agent, seed=1)
    for action in ["right", "up", "down", "left", "right", "up", "up", "up"]:
        stepper.step(action)
    assert agent.confirmations_needed() > 1 and agent.belief.agent == (1, 3)
    predictor, start = agent.model()
    bump = predictor.predict(start.cells, start.anchors, start.inventory, "up")
    assert predictor.foresees_nothing(start.cells, start.anchors, start.inventory, "up") \
        if vouched else (bump is not None and bump.certainty < 1.0)


@pytest.mark.parametrize("wayless", [True, False])
def test_a_stay_that_moved_the_agent_as_up_does_is_a_slip(wayless):
    """A world with up, down and stay, seen to slip on the first step (up went down). Stay
    then keeps the agent in place three times, and the fourth time moves it up, as up does:
    with ``wayless_slips`` that is a slip, and nothing says that staying moves the agent;
    without, staying moving the agent up is learned."""
    level = OPEN_FIELD.replace("name: field\n", "name: field\nactions: up down stay\n")
    inner = Slipping(GridWorld(parse_level(level)), "up", "down", {1})
    env = Slipping(inner, "stay", "up", {6})
    agent = NaceAgent(env.spec, AgentConfig(wayless_slips=wayless), seed=1)
    stepper = AgentRun(env, agent, seed=1)
    for action in ("up", "up", "stay", "stay", "stay"):
        stepper.step(action)
    assert agent._slips == 1
    stepper.step("stay")
    assert agent.slipped == ("up" if wayless else None)
    moves_on_stay = [rule for rule in agent.knowledge.rules
                     if rule.action == "stay" and rule.result == "x"]
    assert bool(moves_on_stay) is not wayless


@pytest.mark.parametrize("stays", [True, False])
def test_a_slip_into_the_wall_beside_the_food_does_not_teach_that_the_food_blocks(stays):
    """Food with the cat, seed 1 at 0.1: asked to step right into the food, the agent slipped
    up into the wall and stayed. Its rules foresaw a step up there taking it out of its cell
    and putting it nowhere, so the slip was not explained, and it learned that stepping into
    food with a wall beyond keeps it where it is; it ate once in 255 steps. With
    ``stays_unless_placed`` the step up foresees the agent staying, the slip is explained,
    and the food keeps being eaten. (The slip mechanisms that came later are left off, and
    ``brief_in_moving_worlds``: they take this run another way, and it is this run's step
    36 that the test is about.)"""
    config = AgentConfig(stays_unless_placed=stays, slips_excuse=False, vouched_outcomes=False,
                         brief_in_moving_worlds=False)
    env, agent = prepare(resolve_level("food-with-cat"), config, seed=1, slippery=0.1)
    score = run(env, agent, 50, seed=1).score
    assert (score >= 3) if stays else (score == 1)


@pytest.mark.parametrize("excuse", [True, False])
def test_a_slip_on_the_way_to_a_goal_does_not_make_the_plan_overdue(excuse):
    """Soccer at 0.1: a slip that pushes the ball aside makes the plan to the goal late. Taken
    for a sign that the rules are wrong, the delay has the agent leave rules out at random;
    without the rule that pushes a ball back, caution refuses the pushes toward the goal and
    the agent goes off to be curious. With ``slips_excuse`` a slip is no such sign, and seed 3
    scores 14 goals in 200 steps instead of 12."""
    config = AgentConfig(slips_excuse=excuse, vouched_outcomes=False)
    env, agent = prepare(resolve_level("soccer"), config, seed=3, slippery=0.1)
    score = run(env, agent, 200, seed=3).score
    assert (score >= 14) if excuse else (score <= 12)


def test_where_the_world_moves_a_cautious_search_cut_short_is_not_made_again_boldly(
        monkeypatch):
    """Food with the cat at 0.1, seed 3, step 114: the cautious search runs out of its 8,000
    states with nothing worth following. With the cat foreseen to walk, searching again
    without caution would cost as much again (with ``bold_in_moving_worlds`` on, as it was
    before, those made the slowest steps of any level under noise)."""
    from nace_cli.agent import agent as agent_module
    from nace_cli.targets import new_agent, open_target

    search = agent_module.search

    def searched(config: AgentConfig) -> list[tuple[bool, int]]:
        """Whether each search of the step was cautious, and the states it went through."""
        target = open_target("food-with-cat", slippery=0.1)
        agent = new_agent(target, config, 3)
        walked = AgentRun(target.env, agent, 3)
        for _ in range(113):
            walked.step()
        made = []

        def counted(*args, **kwargs):
            found = search(*args, **kwargs)
            made.append((args[8] is not None, found.states))  # ``allows``: caution's check
            return found

        monkeypatch.setattr(agent_module, "search", counted)
        walked.next_decision()
        monkeypatch.undo()
        assert agent.model()[0].world_moves
        return made

    cautious_only = searched(AgentConfig())
    assert len(cautious_only) == 1 and cautious_only[0][0]
    assert cautious_only[0][1] >= AgentConfig().max_states  # cut short
    both = searched(AgentConfig(bold_in_moving_worlds=True))
    assert [cautious for cautious, _ in both] == [True, False]
