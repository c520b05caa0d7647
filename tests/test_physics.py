"""Object behaviour as ASCII frames: a start map, the actions, the whole map after the last one."""

from __future__ import annotations

import textwrap

import pytest

from nace_cli.world import GridWorld, Observation, parse_level

STAY = "actions: left right up down stay\n"
"""Header for maps where the agent waits while something else moves."""


def art(text: str) -> list[str]:
    """The rows of a frame drawn in a triple-quoted string, padded as the level parser pads."""
    lines = textwrap.dedent(text).strip("\n").split("\n")
    width = max(len(line.rstrip()) for line in lines)
    return [line.rstrip().ljust(width) for line in lines]


def make_world(start: str, header: str = "", seed: int = 0,
               slippery: float | None = None) -> GridWorld:
    level = parse_level(header + "map:\n" + "\n".join(art(start)), source="<test>")
    world = GridWorld(level, slippery=slippery)
    world.reset(seed)
    return world


def play(start: str, actions: str, expected: str, reward: int = 0, values: tuple = (0,),
         header: str = "", seed: int = 0, events: tuple | None = None) -> Observation:
    """Play ``actions`` (space-separated) from ``start``; check the last step's frame and values."""
    world = make_world(start, header, seed)
    for action in actions.split():
        observation = world.step(action)
    assert world.render_rows() == art(expected)
    assert observation.reward == reward
    assert observation.values == values
    if events is not None:
        assert observation.events == events
    return observation


def where(rows: list[str], glyph: str) -> list[tuple[int, int]]:
    return [(r, c) for r, row in enumerate(rows) for c, g in enumerate(row) if g == glyph]


def erase(rows: list[str], glyph: str) -> list[str]:
    return [row.replace(glyph, " ") for row in rows]


# --- moving --------------------------------------------------------------------------------


def test_free_move():
    play("""
        ooooo
        ox  o
        ooooo
        """, "right", """
        ooooo
        o x o
        ooooo
        """, events=())


def test_wall_bump_leaves_the_agent_in_place():
    play("""
        oooo
        oxoo
        o  o
        oooo
        """, "right", """
        oooo
        oxoo
        o  o
        oooo
        """)


def test_the_map_edge_blocks_like_a_wall():
    play("""
        x  o
         o o
        """, "left up", """
        x  o
         o o
        """)


def test_stay_and_unknown_actions():
    world = make_world("""
        oooo
        ox o
        oooo
        """, header=STAY)
    assert world.step("stay").agent == (1, 1)
    with pytest.raises(ValueError):
        world.step("jump")
    with pytest.raises(ValueError):
        make_world("ox o").step("stay")  # not one of this level's actions


# --- consumed on entering ------------------------------------------------------------------


def test_food_is_eaten_and_reappears_on_a_free_cell():
    play("""
        oooo
        oxfo
        oooo
        """, "right", """
        oooo
        ofxo
        oooo
        """, reward=1, values=(1,), events=("food taken",))


ROOM_WITH_FOOD = """
    ooooooo
    oxf   o
    o     o
    o  o  o
    ooooooo
    """


def test_food_respawn_position_depends_only_on_the_seed():
    def respawned_at(seed: int) -> tuple[int, int]:
        world = make_world(ROOM_WITH_FOOD, seed=seed)
        observation = world.step("right")
        assert observation.reward == 1
        rows = world.render_rows()
        (food,) = where(rows, "f")
        start = art(ROOM_WITH_FOOD)
        assert start[food[0]][food[1]] in " x"  # free before, or where the agent stood
        assert erase(rows, "f") == art("""
            ooooooo
            o x   o
            o     o
            o  o  o
            ooooooo
            """)
        return food

    assert respawned_at(7) == respawned_at(7)
    assert len({respawned_at(seed) for seed in range(20)}) > 1


def test_battery_is_collected_once():
    play("""
        ooooo
        oxb o
        ooooo
        """, "right", """
        ooooo
        o x o
        ooooo
        """, reward=1, values=(1,), events=("battery taken",))


def test_key_is_picked_up():
    play("""
        ooooo
        oxk o
        ooooo
        """, "right", """
        ooooo
        o x o
        ooooo
        """, values=(0, 1))


def test_door_opens_with_a_key_which_is_used_up():
    play("""
        oooooo
        oxkD o
        oooooo
        """, "right right", """
        oooooo
        o  x o
        oooooo
        """, values=(0, 0), events=("door entered",))


def test_door_stays_shut_without_a_key():
    play("""
        oooooo
        oxD ko
        oooooo
        """, "right", """
        oooooo
        oxD ko
        oooooo
        """, values=(0, 0), events=())


def test_fence_costs_a_point_and_is_destroyed():
    play("""
        ooooo
        oxz o
        ooooo
        """, "right", """
        ooooo
        o x o
        ooooo
        """, reward=-1, values=(-1,))


def test_trash_is_trodden_away():
    play("""
        ooooo
        oxt o
        ooooo
        """, "right", """
        ooooo
        o x o
        ooooo
        """, reward=0, values=(0,))


# --- cup and table -------------------------------------------------------------------------


def test_cup_swaps_places_with_the_agent():
    play("""
        ooooo
        oxu o
        ooooo
        """, "right", """
        ooooo
        oux o
        ooooo
        """)


def test_cup_right_above_the_table_is_put_away_and_reappears():
    start = """
        oooooo
        o  xuo
        oooToo
        """
    world = make_world(start)
    observation = world.step("right")
    assert observation.events == ("cup on table",)
    assert observation.reward == 0
    rows = world.render_rows()
    assert erase(rows, "u") == art("""
        oooooo
        o   xo
        oooToo
        """)
    (cup,) = where(rows, "u")
    assert cup in [(1, 1), (1, 2), (1, 3)]  # the free cells after the swap


# --- eggs, nests and the chicken -----------------------------------------------------------


def test_egg_is_taken_and_leaves_a_nest_while_the_agent_stays():
    play("""
        ooooo
        oxO o
        ooooo
        """, "right", """
        ooooo
        ox_ o
        ooooo
        """, values=(0, 1), events=("egg taken",))


def test_no_second_egg_is_taken_while_holding_one():
    play("""
        ooooo
        oOxOo
        ooooo
        """, "left right", """
        ooooo
        o_xOo
        ooooo
        """, values=(0, 1), events=())


def test_a_held_egg_goes_back_into_an_empty_nest():
    play("""
        ooooo
        o_xOo
        ooooo
        """, "right left", """
        ooooo
        oOx_o
        ooooo
        """, values=(0, 0), events=("egg put back",))


def test_the_chicken_takes_a_held_egg_for_a_point():
    play("""
        ooooo
        oOx4o
        ooooo
        """, "left right", """
        ooooo
        o_x4o
        ooooo
        """, reward=1, values=(1, 0), events=("egg delivered",))


def test_the_chicken_ignores_an_agent_without_an_egg():
    play("""
        oooo
        ox4o
        oooo
        """, "right", """
        oooo
        ox4o
        oooo
        """, values=(0, 0), events=())


# --- soccer --------------------------------------------------------------------------------


def test_ball_is_pushed_and_the_agent_follows():
    play("""
        ooooo
        ox0 o
        ooooo
        """, "right", """
        ooooo
        o x0o
        ooooo
        """)


@pytest.mark.parametrize("start", ["ox0o", "ox00 o", "ox0T o", "ox0b o"])
def test_ball_is_blocked_by_anything_but_free_floor_fence_or_goal(start):
    play(start, "right", start)


def test_ball_breaks_a_fence_and_stays():
    play("""
        ooooo
        ox0zo
        ooooo
        """, "right", """
        ooooo
        ox0 o
        ooooo
        """, reward=0, values=(0,), events=("ball broke a fence",))


def test_ball_into_the_goal_scores_and_a_new_ball_appears_with_room_around_it():
    # (2, 2) is the only interior free cell whose four neighbours are free after the goal.
    play("""
        ooooooo
        o   ooo
        o   ooo
        o   ooo
        ox0Hooo
        ooooooo
        """, "right", """
        ooooooo
        o   ooo
        o 0 ooo
        o   ooo
        o xHooo
        ooooooo
        """, reward=1, values=(1,), events=("goal",))


def test_new_ball_lands_on_an_interior_cell_with_four_free_neighbours():
    start = """
        oooooooooo
        o        o
        o  o     o
        o       to
        ox0H     o
        oooooooooo
        """
    for seed in range(10):
        world = make_world(start, seed=seed)
        assert world.step("right").reward == 1
        rows = world.render_rows()
        (ball,) = where(rows, "0")
        r, c = ball
        assert 0 < r < len(rows) - 1 and 0 < c < len(rows[0]) - 1
        assert all(rows[r + dr][c + dc] == " " for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)))


# --- sokoban -------------------------------------------------------------------------------


def test_box_is_pushed_and_the_agent_follows():
    play("""
        ooooo
        ox# o
        ooooo
        """, "right", """
        ooooo
        o x#o
        ooooo
        """, values=(0,))


def test_box_pushed_onto_a_target_is_placed_for_a_point():
    play("""
        ooooo
        ox#=o
        ooooo
        """, "right", """
        ooooo
        o x*o
        ooooo
        """, reward=1, values=(1,), events=("box placed",))


@pytest.mark.parametrize("start", ["ox#o", "ox## o", "ox#* o", "ox#z o", "ox#t o"])
def test_box_is_blocked_by_anything_but_free_floor_or_a_target(start):
    play(start, "right", start)


# --- self-moving objects -------------------------------------------------------------------


def test_pong_ball_rolls_left():
    play("""
        ooooooo
        ox   co
        ooooooo
        """, "stay", """
        ooooooo
        ox  c o
        ooooooo
        """, header=STAY)


def test_catch_scores_and_the_ball_reenters_in_the_rightmost_column():
    # The rightmost column is open only in row 2, so that is where the ball comes back.
    play("""
        oooooo
        oo   o
        ooxc
        oo   o
        oooooo
        """, "stay", """
        oooooo
        oo   o
        oox  c
        oo   o
        oooooo
        """, reward=1, values=(1,), header=STAY, events=("catch",))


def test_catch_counts_the_agent_where_it_moved_this_step():
    play("""
        oooooo
        oox  o
        oo c
        oo   o
        oooooo
        """, "down", """
        oooooo
        oo   o
        oox  c
        oo   o
        oooooo
        """, reward=1, values=(1,), events=("catch",))


def test_reentering_ball_takes_a_random_free_row_of_the_rightmost_column():
    start = """
        oooooooo
        oo
        ooxc
        oo
        oo    o
        oo
        oooooooo
        """
    rows_seen = set()
    for seed in range(12):
        world = make_world(start, header=STAY, seed=seed)
        world.step("stay")
        (ball,) = where(world.render_rows(), "c")
        assert ball[1] == 7 and ball[0] in (1, 2, 3, 4, 5)
        rows_seen.add(ball[0])
    assert len(rows_seen) > 1


def test_pong_ball_is_missed_at_the_wall():
    play("""
        oooooo
        oc
        ox   o
        oooooo
        """, "stay", """
        oooooo
        o    c
        ox   o
        oooooo
        """, reward=0, values=(0,), header=STAY, events=("ball missed",))


def test_cat_walks_down():
    play("""
        oooo
        oxvo
        o  o
        oooo
        """, "stay", """
        oooo
        ox o
        o vo
        oooo
        """, header=STAY)


def test_cat_turns_round_at_a_wall():
    play("""
        oooo
        ox o
        o vo
        oooo
        """, "stay", """
        oooo
        ox o
        o ^o
        oooo
        """, header=STAY)


def test_cat_walking_up_turns_round_at_a_wall():
    play("""
        oooo
        ox^o
        o  o
        oooo
        """, "stay", """
        oooo
        oxvo
        o  o
        oooo
        """, header=STAY)


def test_cat_turns_round_when_the_agent_has_just_stepped_in_its_way():
    play("""
        oooo
        o xo
        o^ o
        oooo
        """, "left", """
        oooo
        ox o
        ov o
        oooo
        """)


def test_the_agent_cannot_walk_into_a_cat():
    play("""
        ooooo
        oxv o
        o   o
        ooooo
        """, "right", """
        ooooo
        ox  o
        o v o
        ooooo
        """)


# --- level settings ------------------------------------------------------------------------

OPEN_ROOM = """
    oooooooooooooo
    o            o
    o            o
    o x          o
    o            o
    o            o
    oooooooooooooo
    """


def moves(world: GridWorld, action: str, steps: int) -> list[tuple[int, int]]:
    positions = [world.board.agent]
    for _ in range(steps):
        positions.append(world.step(action).agent)
    return [(b[0] - a[0], b[1] - a[1]) for a, b in zip(positions, positions[1:])]


def test_slippery_replaces_actions_and_depends_only_on_the_seed():
    slipped = moves(make_world(OPEN_ROOM, slippery=1.0, seed=3), "right", 8)
    assert any(move != (0, 1) for move in slipped)  # right always succeeds in this room
    assert moves(make_world(OPEN_ROOM, slippery=1.0, seed=3), "right", 8) == slipped
    assert moves(make_world(OPEN_ROOM, slippery=0.0, seed=3), "right", 8) == [(0, 1)] * 8


def test_slippery_header_applies_unless_overridden():
    header = "slippery: 1\n"
    assert any(move != (0, 1) for move in moves(make_world(OPEN_ROOM, header, seed=1), "right", 8))
    level = parse_level(header + "map:\n" + "\n".join(art(OPEN_ROOM)))
    world = GridWorld(level, slippery=0.0)
    world.reset(1)
    assert moves(world, "right", 8) == [(0, 1)] * 8


def test_episode_length_ends_the_episode():
    world = make_world(OPEN_ROOM, header="episode-length: 3\n")
    steps = [world.step("right") for _ in range(3)]
    assert [o.episode_end for o in steps] == [False, False, True]
    assert [o.timed_out for o in steps] == [False, False, True]
    with pytest.raises(RuntimeError):
        world.step("right")
    observation = world.reset()
    assert not observation.episode_end and observation.values == (0,)
    assert world.render_rows() == art(OPEN_ROOM)


def test_ends_when_gone_ends_the_episode_with_the_last_object():
    world = make_world("""
        oooooo
        oxbb o
        oooooo
        """, header="ends-when-gone: battery\n")
    assert not world.step("right").episode_end
    last = world.step("right")
    assert last.episode_end and last.values == (2,)
    assert last.events == ("battery taken", "level complete")
    assert not last.timed_out


def test_an_episode_finished_on_its_last_step_did_not_time_out():
    world = make_world("""
        oooooo
        oxbb o
        oooooo
        """, header="ends-when-gone: battery\nepisode-length: 2\n")
    world.step("right")
    last = world.step("right")
    assert last.episode_end and not last.timed_out


def test_box_level_ends_when_the_last_box_is_placed():
    world = make_world("""
        oooooo
        ox#= o
        oooooo
        """, header="ends-when-gone: box\n")
    assert world.step("right").episode_end


# --- what the agent sees -------------------------------------------------------------------

SEEN = """
    oooooooo
    ox  f  o
    o  oo  o
    o b  t o
    o      o
    oooooooo
    """


def test_view_window_is_clipped_at_the_map_edge():
    world = make_world(SEEN, header="view: 2 1\n")
    observation = world.reset()
    assert observation.origin == (0, 0)
    assert observation.agent == (1, 1)
    assert observation.window == ("oooo", "ox  ", "o  o")


def test_view_window_origin_follows_the_agent():
    world = make_world(SEEN, header="view: 2 1\n")
    world.step("down")
    world.step("right")
    observation = world.step("right")  # bumps the wall at (2, 3)
    assert observation.agent == (2, 2)
    assert observation.origin == (1, 0)
    assert observation.window == ("o   f", "o xoo", "o b  ")
    full = world.render_rows()
    for (r, c), glyph in observation.cells():
        assert full[r][c] == glyph


def test_view_window_at_the_far_corner():
    world = make_world(SEEN, header="view: 3 2\n")
    for action in "down down down right right right right right".split():
        observation = world.step(action)
    assert observation.agent == (4, 6)
    assert observation.origin == (2, 3)
    assert observation.window == ("oo  o", "  t o", "   xo", "ooooo")
