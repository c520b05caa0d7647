"""The all-knowing reference: the shortest way to a gain over the simulator's own states, the
scores that sets the ceiling at, and `nace oracle`."""

from __future__ import annotations

import json

from nace_cli.study.reference import run_reference
from nace_cli.world.level import parse_level, resolve_level
from nace_cli.world.search import shortest_gain
from nace_cli.world.simulator import GridWorld


def world_of(*rows: str, header: str = "") -> GridWorld:
    world = GridWorld(parse_level(header + "map:\n" + "\n".join(rows)))
    world.reset(0)
    return world


def test_the_search_finds_the_shortest_way_and_leaves_the_world_as_it_was():
    world = world_of("oooooooo",
                     "ox o  fo",
                     "o  o   o",
                     "o      o",
                     "oooooooo")
    before = world.state_key()
    found = shortest_gain(world)
    assert world.state_key() == before
    assert len(found.plan) == 9 and found.net == 1
    for action in found.plan:
        world.step(action)
    assert world.score == 1


def test_a_fence_is_crossed_when_the_food_beyond_pays_for_it_and_not_two():
    fenced = world_of("oooooooo",
                      "ox zf  o",
                      "oooooooo")
    assert shortest_gain(fenced).plan == ("right", "right", "right")
    double = world_of("oooooooo",
                      "ox zzf o",
                      "oooooooo")
    assert shortest_gain(double).plan == ()


def test_a_ball_is_pushed_into_the_goal_from_the_right_side():
    world = world_of("ooooooo",
                     "o     o",
                     "o  0 Ho",
                     "ox    o",
                     "ooooooo")
    found = shortest_gain(world)
    assert found.plan[-2:] == ("right", "right")
    for action in found.plan:
        world.step(action)
    assert world.score == 1


def test_the_objective_counts_as_a_gain_where_it_earns_no_score():
    world = GridWorld(resolve_level("cup-on-table"))
    result = run_reference(world, 120, seed=1)
    assert result.score == 0 and result.objectives >= 2


def test_the_reference_sets_the_ceiling_of_the_shipped_levels():
    # Each at or above what the agent reaches (README table), and the sokoban puzzle at the
    # best it allows (benchmarks/best_score.py: 1).
    for name, least in (("soccer", 25), ("food", 40), ("electric-fences", 40),
                        ("food-with-cat", 30), ("pong", 30)):
        result = run_reference(GridWorld(resolve_level(name)), 300, seed=1)
        assert result.score >= least, (name, result.score)
    puzzle = run_reference(GridWorld(resolve_level("sokoban-puzzle")), 60, seed=1)
    assert puzzle.score == 1


def test_the_same_seed_gives_the_same_run():
    def scores(seed):
        result = run_reference(GridWorld(resolve_level("food")), 100, seed)
        return [result.score_at[k] for k in sorted(result.score_at)]
    assert scores(3) == scores(3)
    assert scores(3) != scores(4)  # the food reappears elsewhere


def test_oracle_prints_the_summary_of_nace_run(nace):
    ran = json.loads(nace("run", "soccer", "--json", "--steps", "20", "--no-save").stdout)
    result = nace("oracle", "soccer", "--json", "--steps", "100", "--seed", "1")
    assert result.exit_code == 0, result.output
    figures = json.loads(result.stdout)
    assert set(figures) == set(ran)
    assert figures["steps"] == 100 and figures["score"] >= 8
    assert figures["behaviours"]["SEARCH"] > 0
