"""The agent learning whole levels: fixed seeds, asserted outcomes, reproducible trajectories,
and nothing read from the simulator but the environment interface.

Thresholds sit well below what the agent reached when these tests were written (measured on
the same seeds; see the comments), so that tuning does not trip them but a broken learner does.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from typing import Optional

import pytest

from nace_cli.agent import agent as agent_module
from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.runner import AgentRun, RunResult, StepReport, prepare, run
from nace_cli.world import GridWorld, Observation, parse_level, resolve_level
from nace_cli.world.env import EnvSpec
from nace_cli.world.generate import generate

ROOM = """\
name: room
description: a 7 x 5 room with food
map:
ooooooo
ox   fo
o     o
o     o
ooooooo
"""


def trajectory(env, agent: NaceAgent, steps: int, seed: int):
    """Run, recording every action, behaviour and observation."""
    record: list = []

    def on_step(report: StepReport) -> None:
        record.append((report.decision.action, report.decision.behaviour, report.observation,
                       report.score))

    result = run(env, agent, steps, seed, on_step)
    return result, record


def knowledge_of(agent: NaceAgent) -> dict:
    return {rule: (e.positive, e.negative) for rule, e in agent.knowledge.rules.items()}


# --- learning ------------------------------------------------------------------------------


def test_the_agent_learns_to_collect_food_in_the_food_level():
    # measured: seed 0 scores 21 in 150 steps (seeds 0-9: 15 to 22), first food at step 12
    env, agent = prepare(resolve_level("food"), AgentConfig(), seed=0)
    result = run(env, agent, 150, seed=0)
    assert result.steps == 150
    assert result.score >= 10
    assert result.first_reward_step is not None and result.first_reward_step <= 40
    assert result.events["food taken"] == result.score
    assert result.behaviours["ACHIEVE"] >= 20
    # it learned the moves in all four directions, and what food does
    actions = {rule.action for rule in agent.knowledge.rules}
    assert actions == {"left", "right", "up", "down"}
    assert any(rule.reward == 1 and rule.result == "x" for rule in agent.knowledge.rules)


def test_the_agent_learns_a_small_room_quickly():
    # measured (100 steps): seeds 0-9 score 31 to 37, first food by step 10; before the
    # predictor stopped applying half-matching rules about food far from the agent, seeds 5, 6
    # and 9 stayed curious and scored 8, 5 and 3
    level = parse_level(ROOM, source="<room>")
    scores = []
    for seed in range(10):
        env = GridWorld(level)
        agent = NaceAgent(env.spec, AgentConfig(), seed=seed)
        result = run(env, agent, 100, seed)
        assert result.first_reward_step is not None and result.first_reward_step <= 25, seed
        assert result.score >= 12, (seed, result.score)
        scores.append(result.score)
    assert sum(scores) >= 200


def test_the_agent_goes_to_meet_the_pong_ball_and_learns_to_catch_it():
    # measured (200 steps): seed 1 catches 22, first at step 9; seed 4: 21, first at 19.
    # Without encounter curiosity seed 1 caught nothing in its first 150 steps.
    env, agent = prepare(resolve_level("pong"), AgentConfig(), seed=1)
    result = run(env, agent, 200, seed=1)
    assert result.first_event_step.get("catch", 999) <= 40
    assert result.events["catch"] >= 12
    assert result.events["catch"] > result.events.get("ball missed", 0)


WALL_CATCH = """\
name: wall-catch
view: 4 3
actions: up down stay
symmetric: no
map:
oooooooo
oo
oo
oox  c
oooooooo
"""


@pytest.mark.parametrize("blocked", [True, False])
def test_a_catch_made_pressing_against_the_wall_is_learned_where_the_agent_stood(blocked):
    """The agent presses down against the bottom wall while the ball rolls into it: the
    catch came from where the agent stood, beside the ball. With ``blocked_destinations``
    that is what it learns, for staying put there and for the moves that end there; without
    it the move is taken to have gone down, and the catch is learned for standing one cell
    below the ball's row, where no ball is caught."""
    env = GridWorld(parse_level(WALL_CATCH))
    agent = NaceAgent(env.spec, AgentConfig(blocked_destinations=blocked), seed=1)
    stepper = AgentRun(env, agent, seed=1)
    for _ in range(3):
        report = stepper.step("down")
        assert report.observation.agent == (3, 2)
    assert report.observation.reward == 1
    paying = {(rule.action, rule.conditions) for rule in agent.knowledge.rules
              if rule.reward > 0}
    beside = ("stay", ((0, -1, "x"), (0, 0, "c")))
    from_above = ("down", ((-1, -1, "x"), (0, 0, "c")))
    one_off = ("stay", ((0, 0, "c"), (1, -1, "x")))
    assert (beside in paying and from_above in paying) is blocked
    assert (one_off in paying) is not blocked


WIDE_CUP = """\
name: wide-cup
objective: cup above table
map:
oooooooooooooooooooooooo
o                      o
o                      o
o  oo                  o
o                      o
o              o       o
o       oo     o     o o
o           oo o       o
o  u                   o
o        o          xo o
oooo   ooo       T     o
oooooooooooooooooooooooo
"""


def run_of(level_text: str, seed: int, steps: int, **settings) -> RunResult:
    """A run of the agent, with ``settings`` over the defaults, on a level's text."""
    env = GridWorld(parse_level(level_text))
    return run(env, NaceAgent(env.spec, AgentConfig(**settings), seed=seed), steps, seed=seed)


@pytest.mark.parametrize("deep", [True, False])
def test_a_cup_across_a_wide_room_is_brought_to_the_table_by_a_deeper_search(deep):
    """``nace generate cup-on-table --width 24 --height 12 --seed 1``: the cup is fourteen
    columns from the table, and bringing it there a swap at a time takes more states than
    one search's budget. With ``deep_searches`` the search that ran out of budget is made
    again with a larger one, and the cup is put on the table; without, the agent explores."""
    result = run_of(WIDE_CUP, 1, 300, deep_searches=deep)
    assert (result.objectives >= 2) is deep
    assert (result.objectives == 0) is not deep


@pytest.mark.parametrize("brief", [True, False])
def test_a_cup_that_vanishes_once_on_the_table_does_not_teach_that_swaps_make_it_vanish(brief):
    """``nace generate cup-on-table --width 24 --height 12 --seed 4``, agent seed 2: the cup
    put on the table reappears elsewhere on the step it got there. Learned from as seen, that
    step makes a rule that a swap with the cup leaves the agent's cell empty, as certain as
    the swaps seen before; the agent then foresees every swap destroy the cup and never
    brings it to the table again. With ``brief_objectives`` the step is learned from as the
    agent foresaw it at the objective's cells (measured: 3 placements by step 110, 1 without)."""
    result = run_of(generate("cup-on-table", 24, 12, 4), 2, 110, brief_objectives=brief)
    if brief:
        assert result.objectives >= 3
    else:
        assert result.objectives == 1


@pytest.mark.parametrize("untried", [True, False])
def test_food_never_walked_into_is_worth_a_try(untried):
    """``nace generate food-with-cat --seed 8``, agent seed 2: the food lies in a corner the
    agent has mapped, and its rule for leaving a cell holds in full while the one for
    arriving fails on the food. Foreseen to vanish into the food, for certain, the agent
    never tries it and eats nothing in 300 steps; with ``untried_arrivals`` a value never
    walked into counts as a cell not seen yet (measured: 14 foods by step 150, 42 by 300)."""
    result = run_of(generate("food-with-cat", 12, 7, 8), 2, 150, untried_arrivals=untried)
    if untried:
        assert result.score >= 10
    else:
        assert result.score == 0


@pytest.mark.parametrize("moving", [False, True])
def test_no_deeper_search_is_made_where_the_world_moves_by_itself(moving):
    """With the cat walking, a search's states go to the cat's moves, and a deeper search
    costs what eight do for nothing the agent could choose: none is made, unless asked for.
    A small budget makes the searches run out of it often."""
    env = GridWorld(resolve_level("food-with-cat"))
    config = AgentConfig(max_states=300, deep_in_moving_worlds=moving)
    agent = NaceAgent(env.spec, config, seed=1)
    stepper = AgentRun(env, agent, seed=1)
    deepest, moved = 0, 0
    for _ in range(80):
        report = stepper.step()
        deepest = max(deepest, report.decision.states)
        moved += agent.model()[0].world_moves
    assert moved > 40  # the agent foresees the cat walk for most of the run
    assert (deepest > config.max_states + len(env.spec.actions)) is moving


@pytest.mark.parametrize("only_for_gains", [True, False])
def test_no_deeper_search_is_made_where_no_gain_can_come_about(only_for_gains, monkeypatch):
    """On food, with the food out of view, no rule that foresees a reward can match: a
    deeper search could find only something to find out further off. With
    ``deep_only_for_gains`` none is made then; without, the searches that ran out of a
    small budget are made again deeper, all of them with no food on the agent's map. The
    agent eats as much either way."""
    env = GridWorld(resolve_level("food"))
    config = AgentConfig(max_states=300, deep_only_for_gains=only_for_gains)
    agent = NaceAgent(env.spec, config, seed=1)
    real = agent_module.search
    deeper = {"food in sight": 0, "no food": 0}

    def search(predictor, start, actions, age, horizon, queue_bound, max_states, *rest,
               **named):
        if max_states > config.max_states:
            food = agent.codebook.codes.get("f")
            deeper["food in sight" if food is not None and food in start.cells
                   else "no food"] += 1
        return real(predictor, start, actions, age, horizon, queue_bound, max_states, *rest,
                    **named)

    monkeypatch.setattr(agent_module, "search", search)
    result = run(env, agent, 200, seed=1)
    assert result.score >= 20
    assert deeper["food in sight"] == 0
    assert (deeper["no food"] == 0) is only_for_gains


def test_the_agent_pays_for_fences_that_open_a_shorter_way_to_food():
    # measured (300 steps, seed 2): 46 points with paid shortcuts, 4 fences crossed; 34 points
    # without, 1 fence crossed (the one curiosity tried)
    level = resolve_level("electric-fences")
    results = {}
    for paid in (True, False):
        env, agent = prepare(level, AgentConfig(paid_shortcuts=paid), seed=2)
        results[paid] = run(env, agent, 300, seed=2)
    assert results[False].events["fence taken"] == 1
    assert results[True].events["fence taken"] >= 3
    assert results[True].score >= 40 > results[False].score


def test_after_eating_the_agent_looks_for_the_new_food_nearest_first():
    # measured (300 steps, seed 8): 47 points searching the nearest cell not seen since the
    # last food; 41 searching the cell seen longest ago
    level = resolve_level("electric-fences")
    scores = {}
    for stale in (True, False):
        env, agent = prepare(level, AgentConfig(stale_after_gain=stale), seed=8)
        scores[stale] = run(env, agent, 300, seed=8).score
    assert scores[True] >= 45 and scores[False] <= 42


def test_plans_to_food_that_keep_failing_are_doubted():
    # measured (300 steps, seed 8): 29 points doubting plans past the step they promised food
    # by, 25 without (one run only: the level is slow to plan in)
    env, agent = prepare(resolve_level("food-with-cat"), AgentConfig(), seed=8)
    assert run(env, agent, 300, seed=8).score >= 28


def test_no_phantom_cats_keep_the_agent_from_the_food():
    # measured (300 steps, seed 7): 33 points; 17 while rules learned beside the cat, matched
    # in part at the cup, foresaw cats appearing out of the floor (it then ate nothing more
    # from step 200 to step 1,000)
    env, agent = prepare(resolve_level("food-with-cat"), AgentConfig(), seed=7)
    assert run(env, agent, 300, seed=7).score >= 25


def test_knowledge_carries_over_to_a_new_run():
    # measured: after 150 steps of seed 0, seeds 1-3 find food at step 11, 9, 9 (a fresh agent:
    # 14, 22, 22)
    level = resolve_level("food")
    env, trained = prepare(level, AgentConfig(), seed=0)
    run(env, trained, 150, seed=0)
    for seed in (1, 2, 3):
        env = GridWorld(level)
        agent = NaceAgent(env.spec, AgentConfig(), seed=seed,
                          knowledge=copy.deepcopy(trained.knowledge),
                          focus=copy.deepcopy(trained.focus))
        result = run(env, agent, 30, seed)
        assert result.first_reward_step is not None and result.first_reward_step <= 15
        assert result.behaviours["BABBLE"] <= 1


# --- the same seed, the same run -----------------------------------------------------------


BOUNDED = AgentConfig(max_states=3000)
"""A smaller planning budget, only to keep these runs fast whatever the agent's speed."""


@pytest.mark.parametrize("name, seed, steps", [("food", 4, 80), ("food-with-cat", 4, 40)])
def test_same_seed_gives_the_same_trajectory(name, seed, steps):
    level = resolve_level(name)
    runs = []
    for _ in range(2):
        env, agent = prepare(level, BOUNDED, seed=seed)
        result, record = trajectory(env, agent, steps, seed=seed)
        runs.append((result, record, knowledge_of(agent)))
    (first, record1, rules1), (second, record2, rules2) = runs
    assert len(record1) == steps
    assert [r[0] for r in record1] == [r[0] for r in record2]
    assert record1 == record2  # actions, behaviours, observations and scores
    assert (first.score, first.steps, dict(first.behaviours)) == \
        (second.score, second.steps, dict(second.behaviours))
    assert rules1 == rules2


def test_a_different_seed_can_give_a_different_run():
    level = resolve_level("food")
    records = []
    for seed in (0, 1, 2):
        env, agent = prepare(level, BOUNDED, seed=seed)
        records.append(trajectory(env, agent, 30, seed)[1])
    assert len({tuple((a, o) for a, _, o, _ in record) for record in records}) > 1


# --- only the environment interface ------------------------------------------------------


class Narrow:
    """An environment that is nothing but ``spec``, ``reset`` and ``step``: the world is out of
    reach, and observations are rebuilt without their narration (``events``), which is for
    people and not something the agent may learn from."""

    __slots__ = ("spec", "_calls")

    def __init__(self, world: GridWorld) -> None:
        self.spec: EnvSpec = world.spec
        self._calls = (world.reset, world.step)

    @staticmethod
    def _plain(observation: Observation) -> Observation:
        return replace(observation, events=())

    def reset(self, seed: Optional[int] = None) -> Observation:
        return self._plain(self._calls[0](seed))

    def step(self, action: str) -> Observation:
        return self._plain(self._calls[1](action))


@pytest.mark.parametrize("name, seed, steps", [("food", 1, 60), ("food-with-cat", 2, 40)])
def test_the_agent_needs_only_spec_reset_and_step(name, seed, steps):
    level = resolve_level(name)
    env, agent = prepare(level, BOUNDED, seed=seed)
    direct, direct_record = trajectory(env, agent, steps, seed=seed)
    direct_rules = knowledge_of(agent)

    narrow = Narrow(GridWorld(level))
    assert not hasattr(narrow, "render_rows") and not hasattr(narrow, "level")
    agent = NaceAgent(narrow.spec, BOUNDED, seed=seed)
    wrapped, wrapped_record = trajectory(narrow, agent, steps, seed=seed)

    assert [r[0] for r in wrapped_record] == [r[0] for r in direct_record]
    assert [r[2].window for r in wrapped_record] == [r[2].window for r in direct_record]
    assert wrapped.score == direct.score
    assert knowledge_of(agent) == direct_rules


def test_the_agent_knows_only_what_its_window_showed():
    level = resolve_level("food")
    env = GridWorld(level)
    agent = NaceAgent(env.spec, AgentConfig(), seed=0)
    observation = env.reset(0)
    agent.start(observation)
    rows = agent.belief.rows()
    seen = {cell for cell, _ in observation.cells()}
    for r, row in enumerate(rows):
        for c, glyph in enumerate(row):
            if (r, c) in seen:
                assert glyph == env.render_rows()[r][c]
            else:
                assert glyph == "."
    assert len(seen) < level.width * level.height  # the window is smaller than the map
