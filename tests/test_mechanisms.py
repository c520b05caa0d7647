"""The mechanisms this agent adds to the paper's (docs/agent.md), each on a hand-drawn case."""

from __future__ import annotations

import dataclasses
import textwrap
from typing import Optional

import numpy as np
import pytest

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.agent.hypothesizer import Focus, Hypothesizer, Knowledge
from nace_cli.agent.observer import observe
from nace_cli.agent.predictor import Prediction, Predictor
from nace_cli.agent.rules import Evidence, Rule
from nace_cli.agent.state import PAD, Belief, Codebook
from nace_cli.world.env import EnvSpec, Observation

MOVES = ("left", "right", "up", "down")


def rows(text: str) -> tuple[str, ...]:
    lines = textwrap.dedent(text).strip("\n").split("\n")
    width = max(len(line) for line in lines)
    return tuple(line.ljust(width) for line in lines)


def rule(action: str, cells: dict[tuple[int, int], str], result: str, reward: int = 0) -> Rule:
    """A rule from ``{(dx, dy): glyph}`` preconditions, as the paper writes offsets."""
    return Rule(action, (), tuple(sorted((dy, dx, g) for (dx, dy), g in cells.items())), result,
                reward, ())


def seen(belief: Belief, text: str, agent: tuple[int, int], action=None, expected=None,
         unsure=(), foreseen=(), origin=(0, 0)):
    window = rows(text)
    observation = Observation(window, origin, agent, (0,), 0, False)
    return observe(belief, observation, action, expected, True, unsure, foreseen)


def predictor_and_start(belief: Belief, rules: list[tuple[Rule, float]], focus: str,
                        world_curiosity: bool = False, encounter_curiosity: bool = False,
                        doubtful: Optional[dict[Rule, float]] = None,
                        in_the_way: bool = False) -> tuple[Predictor, Prediction]:
    codes = belief.codebook.codes
    focus_codes = [codes[g] for g in focus if g in codes]
    predictor = Predictor(rules, codes, belief.padded_width, focus_codes, where=belief.flat,
                          self_code=codes["x"], world_curiosity=world_curiosity,
                          encounter_curiosity=encounter_curiosity, doubtful=doubtful,
                          encounters_in_the_way=in_the_way)
    anchors = tuple(belief.flat((int(r), int(c)))
                    for r, c in np.argwhere(np.isin(belief.inner, focus_codes)))
    return predictor, Prediction(belief.cells(), anchors, (), 1.0, 0.0, False)


def test_a_window_is_seen_alike_whether_its_rows_are_even_or_not():
    """A window is written into the map cell by cell as it shows them: a rectangle at once,
    rows of different lengths one by one, with '.' a cell hidden from view either way."""
    even, ragged = Belief((3, 6), Codebook()), Belief((3, 6), Codebook())
    window = ("#.x ", "# o.", "####")
    observe(even, Observation(window, (0, 1), (0, 3), (0,), 0, False), None, None)
    observe(ragged, Observation(window[:2] + ("###",), (0, 1), (0, 3), (0,), 0, False),
            None, None)
    assert even.rows(None) == [".#.x .", ".# o..", ".####."]
    assert ragged.rows(None) == [".#.x .", ".# o..", ".###.."]
    assert even.seen_now.tolist() == [[False, True, False, True, True, False],
                                      [False, True, True, True, False, False],
                                      [False, True, True, True, True, False]]
    assert ragged.seen_now[2].tolist() == [False, True, True, True, False, False]


def cat_then_out_of_view() -> Belief:
    """A belief that has seen a cat at the far end of a corridor."""
    belief = Belief((3, 6), Codebook())
    seen(belief, """
        oooooo
        ox  vo
        oooooo""", (1, 1))
    return belief


def test_what_the_agent_foresaw_moves_on_in_its_map_where_it_cannot_see():
    belief = cat_then_out_of_view()
    codes = belief.codebook.codes
    expected = belief.grid.copy()
    expected[PAD + 1, PAD + 4] = codes[" "]  # the cat leaves its cell ...
    expected[PAD + 1, PAD + 3] = codes["v"]  # ... for the one to its left
    # now only the three left columns are in view
    seen(belief, """
        ooo
        o x
        ooo""", (1, 2), "right", expected, foreseen=[(1, 3), (1, 4)])
    assert belief.rows()[1] == "o xv o"
    assert belief.last_seen[1, 3] == 1  # foreseen, not seen: its age goes on


def test_the_agent_is_only_where_it_is_seen_even_where_it_was_foreseen_to_go():
    """A slip turned the agent away from the step it planned: the cell it was foreseen to
    step into is out of view now, and must not keep a second agent there."""
    belief = cat_then_out_of_view()
    codes = belief.codebook.codes
    expected = belief.grid.copy()
    expected[PAD + 1, PAD + 1] = codes[" "]
    expected[PAD + 1, PAD + 2] = codes["x"]  # foreseen: one step right
    # it stayed where it was, and sees only its own column and the one to its left
    seen(belief, """
        oo
        ox
        oo""", (1, 1), "right", expected, foreseen=[(1, 1), (1, 2)])
    assert belief.rows()[1] == "ox  vo"
    assert sum(row.count("x") for row in belief.rows()) == 1


def test_cells_not_foreseen_keep_what_was_last_seen():
    belief = cat_then_out_of_view()
    expected = belief.grid.copy()
    expected[PAD + 1, PAD + 4] = belief.codebook.codes[" "]
    seen(belief, """
        ooo
        o x
        ooo""", (1, 2), "right", expected, foreseen=[])
    assert belief.rows()[1] == "o x vo"


def test_unsure_cells_count_as_mispredicted_even_when_the_guess_came_true():
    belief = Belief((3, 5), Codebook())
    seen(belief, """
        ooooo
        ox  o
        ooooo""", (1, 1))
    expected = belief.grid.copy()
    step = seen(belief, """
        ooooo
        ox  o
        ooooo""", (1, 1), "left", expected, unsure=[(1, 1)])
    assert step.mismatched[1, 1] and step.mismatched.sum() == 1


def test_a_certain_cat_does_not_hide_the_agents_uncertainty_and_the_reverse():
    belief = Belief((5, 7), Codebook())
    seen(belief, """
        ooooooo
        o  v  o
        o     o
        oxk   o
        ooooooo""", (3, 1))
    belief.codebook.code("^")  # seen before, elsewhere
    cat_walks = [(rule("left", {(0, 0): "v", (0, 1): " "}, " "), 0.9),
                 (rule("left", {(0, -1): "v", (0, 0): " "}, "v"), 0.9)]
    step_right = [(rule("right", {(-1, 0): "x", (0, 0): " "}, "x"), 0.9),
                  (rule("right", {(0, 0): "x", (1, 0): " "}, " "), 0.9)]
    cat_walks_right = [(r.for_action("right"), e) for r, e in cat_walks]
    predictor, start = predictor_and_start(belief, step_right + cat_walks_right, "xv")
    into_key = predictor.predict(start.cells, start.anchors, (), "right")
    assert into_key.certainty < 1.0  # the key ahead is new to the agent, whatever the cat does
    # a certain bump into the wall, and a rule about the cat that matches in part only: the
    # cat is watched, not planned for, unless asked
    only_cat = [(rule("left", {(0, 0): "v", (0, 1): " ", (0, -1): " "}, "^"), 0.9),
                (rule("left", {(-1, 0): "o", (0, 0): "x"}, "x"), 0.9)]
    predictor, start = predictor_and_start(belief, only_cat, "xv")
    blind = predictor.predict(start.cells, start.anchors, (), "left")
    assert blind is None or blind.certainty == 1.0
    predictor, start = predictor_and_start(belief, only_cat, "xv", world_curiosity=True)
    curious = predictor.predict(start.cells, start.anchors, (), "left")
    assert curious is not None and curious.certainty < 1.0


def test_a_reward_foreseen_by_a_weaker_rule_is_not_hidden_by_a_stronger_one():
    belief = Belief((3, 6), Codebook())
    seen(belief, """
        oooooo
        o xc o
        oooooo""", (1, 2))
    leaves = (rule("stay", {(0, 0): "c", (1, 0): " "}, " "), 0.98)
    caught = (rule("stay", {(-1, 0): "x", (0, 0): "c"}, " ", reward=1), 0.8)
    predictor, start = predictor_and_start(belief, [leaves, caught], "xc")
    predicted = predictor.predict(start.cells, start.anchors, (), "stay")
    assert predicted.reward == 1 and predicted.desired


def test_a_gain_is_possible_only_where_its_rule_can_match_in_full():
    """The rule for eating reads the agent and the food: with the food gone from the map no
    gain can come about, unless another rule brings food about from what the map holds
    (a cupboard that gives food)."""
    belief = Belief((3, 7), Codebook())
    seen(belief, """
        ooooooo
        o x f*o
        ooooooo""", (1, 2))
    codes = belief.codebook.codes
    eat = (rule("right", {(0, 0): "x", (1, 0): "f"}, "x", reward=1), 0.9)
    predictor, start = predictor_and_start(belief, [eat], "x")
    assert predictor.gain_possible(start.cells)
    eaten = start.cells.replace(bytes([codes["f"]]), bytes([codes[" "]]))
    assert not predictor.gain_possible(eaten)
    cupboard = (rule("left", {(0, 0): "*", (-1, 0): "x"}, "f"), 0.9)
    with_cupboard, _ = predictor_and_start(belief, [eat, cupboard], "x")
    assert with_cupboard.gain_possible(eaten)
    without_cupboard = eaten.replace(bytes([codes["*"]]), bytes([codes[" "]]))
    assert not with_cupboard.gain_possible(without_cupboard)


def learn_one_step(before: str, after: str, agent_at, agent_after, action: str) -> Knowledge:
    drawn = rows(before)
    belief = Belief((len(drawn), len(drawn[0])), Codebook())
    focus = Focus()
    first = seen(belief, before, agent_at)
    focus.update(belief.inner, first.changed, belief.codebook, belief.agent)
    step = seen(belief, after, agent_after, action, belief.grid.copy())
    focus.update(belief.inner, step.changed, belief.codebook, belief.agent)
    knowledge = Knowledge()
    Hypothesizer(AgentConfig(), MOVES, True, True).learn(knowledge, step, belief.codebook,
                                                         focus, None)
    return knowledge


@pytest.mark.parametrize("explained", [False, True])
@pytest.mark.parametrize("foreseen", [False, True])
def test_a_loss_foreseen_is_not_laid_on_what_rolled_past_behind_the_agent(explained, foreseen):
    """The agent bumps into the ball ahead of it and loses a point while another ball rolls
    away behind it. Unforeseen, the change behind is a hypothesis for the loss like any
    other; foreseen for certain, with ``explained_values``, the rule that foresaw it explains
    it, and no rule about the agent is made from the ball behind."""
    before, after = """
        ooooooo
        obxb  o
        ooooooo""", """
        ooooooo
        obx b o
        ooooooo"""
    belief = Belief((3, 7), Codebook())
    focus = Focus()
    first = seen(belief, before, (1, 2))
    focus.update(belief.inner, first.changed, belief.codebook, belief.agent)
    step = observe(belief, Observation(rows(after), (0, 0), (1, 2), (-1,), -1, False), "left",
                   None)
    focus.update(belief.inner, step.changed, belief.codebook, belief.agent)
    knowledge = Knowledge()
    Hypothesizer(AgentConfig(explained_values=explained), MOVES, True, True).learn(
        knowledge, step, belief.codebook, focus, None, foreseen_values=foreseen)
    blamed = [r for r in knowledge.rules if r.reward == -1]
    if explained and foreseen:
        assert not [r for r in knowledge.rules if r.involves("x")]
    else:
        assert any(r.action == "left" and (0, -1, "x") in r.conditions for r in blamed)


@pytest.mark.parametrize("unpaid", [False, True])
def test_a_correction_beside_the_agents_line_takes_on_no_loss(unpaid):
    """The agent, foreseen to step left, bumps into the ball there and loses a point; a rule
    had foreseen a ball rolling into the cell above and to the left of the agent, and none
    came. That cell is corrected (it stays empty, with the agent where it is) either way;
    with ``unpaid_corrections`` the correction does not take on the point lost, which the
    cell had no part in, while the rule made for the agent's own cell still does."""
    before = """
        ooooooo
        o     o
        obx   o
        ooooooo"""
    belief = Belief((4, 7), Codebook())
    focus = Focus()
    first = seen(belief, before, (2, 2))
    focus.update(belief.inner, first.changed, belief.codebook, belief.agent)
    foresaw = rule("left", {(0, 0): " ", (1, 1): "x"}, "b")
    expected = belief.grid.copy()
    expected[PAD + 1, PAD + 1] = belief.codebook.code("b")
    expected[PAD + 2, PAD + 1], expected[PAD + 2, PAD + 2] = belief.codebook.code("x"), \
        belief.codebook.code(" ")
    step = observe(belief, Observation(rows(before), (0, 0), (2, 2), (-1,), -1, False), "left",
                   expected)
    focus.update(belief.inner, step.changed, belief.codebook, belief.agent)
    knowledge = Knowledge()
    Hypothesizer(AgentConfig(unpaid_corrections=unpaid), MOVES, True, True).learn(
        knowledge, step, belief.codebook, focus, {(1, 1): foresaw})
    corrected = [r for r in knowledge.rules
                 if r.action == "left" and r.conditions == foresaw.conditions]
    assert [r.result for r in corrected] == [" "]
    assert corrected[0].reward == (0 if unpaid else -1)
    assert any(r.action == "left" and r.result == "x" and r.reward == -1
               and (0, -1, "b") in r.conditions for r in knowledge.rules)


def test_a_lone_change_of_an_object_makes_one_hypothesis_per_neighbour():
    knowledge = learn_one_step("""
        ooooo
        o v o
        o o o
        ox  o
        ooooo""", """
        ooooo
        o ^ o
        o o o
        o x o
        ooooo""", (3, 1), (3, 2), "right")
    turned = {r.notation() for r in knowledge.rules if r.result == "^"}
    wall_below = rule("right", {(0, 0): "v", (0, 1): "o"}, "^").notation()
    free_left = rule("right", {(0, 0): "v", (-1, 0): " "}, "^").notation()
    assert wall_below in turned and free_left in turned
    # and, the cat not being the agent, the same for every other action
    assert rule("up", {(0, 0): "v", (0, 1): "o"}, "^") in knowledge.rules


def test_something_appearing_out_of_empty_floor_makes_no_rule():
    knowledge = learn_one_step("""
        oooooo
        ox   o
        o    o
        oooooo""", """
        oooooo
        o x  o
        o   fo
        oooooo""", (1, 1), (1, 2), "right")
    assert not [r for r in knowledge.rules if r.result == "f"]


def test_the_agents_line_is_its_own_cluster():
    """A cat moving beside the agent's path must not become part of the agent's rules."""
    knowledge = learn_one_step("""
        oooooo
        ox   o
        o v  o
        o    o
        oooooo""", """
        oooooo
        o x  o
        o    o
        o v  o
        oooooo""", (1, 1), (1, 2), "right")
    for r in knowledge.rules:
        if r.involves("x"):
            assert "v" not in {g for _, _, g in r.conditions}, r.notation()


BALL_ROLLS = [(rule("stay", {(0, 0): "c", (-1, 0): " "}, " "), 0.9),
              (rule("stay", {(0, 0): " ", (1, 0): "c"}, "c"), 0.9),
              (rule("stay", {(0, 0): "x"}, "x"), 0.9)]
"""A ball rolls left into free floor; waiting leaves the agent where it is."""


def pong_belief(text: str, agent: tuple[int, int]) -> Belief:
    belief = Belief((3, 6), Codebook())
    seen(belief, text, agent)
    return belief


def test_the_agent_is_unsure_of_a_ball_about_to_roll_into_it():
    belief = pong_belief("""
        oooooo
        ox c o
        oooooo""", (1, 1))
    predictor, start = predictor_and_start(belief, BALL_ROLLS, "xc", encounter_curiosity=True)
    first = predictor.predict(start.cells, start.anchors, (), "stay")
    assert first.certainty == 1.0  # the ball rolls on into free floor
    second = predictor.predict(first.cells, first.anchors, (), "stay")
    assert second.certainty < 1.0  # now it would roll into the agent: what then?
    # without encounter curiosity the ball's fate is watched, not planned for
    predictor, start = predictor_and_start(belief, BALL_ROLLS, "xc")
    first = predictor.predict(start.cells, start.anchors, (), "stay")
    second = predictor.predict(first.cells, first.anchors, (), "stay")
    assert second is None or second.certainty == 1.0


@pytest.mark.parametrize("in_the_way", [True, False])
def test_a_ball_sure_to_leave_its_cell_is_unsure_to_arrive_where_the_agent_stands(in_the_way):
    """The rule that the ball's cell empties reads the floor behind the ball, so it holds in
    full with the agent in the ball's way; the rule that brings the ball into the next cell
    fails there only for the agent. With ``encounters_in_the_way`` waiting there is unsure,
    something to find out (the first catch of pong); without, the ball is foreseen to vanish,
    for certain."""
    leaves_floor_behind = [(rule("stay", {(0, 0): "c", (1, 0): " "}, " "), 0.9),
                           (rule("stay", {(0, 0): " ", (1, 0): "c"}, "c"), 0.9)]
    belief = pong_belief("""
        oooooo
        oxc  o
        oooooo""", (1, 1))
    predictor, start = predictor_and_start(belief, leaves_floor_behind, "xc",
                                           encounter_curiosity=True, in_the_way=in_the_way)
    state = predictor.predict(start.cells, start.anchors, (), "stay")
    assert state is not None
    assert (state.certainty < 1.0) is in_the_way


def test_a_rule_failing_beside_the_agent_too_is_no_encounter():
    # this ball rule also needs free floor above the ball: with a wall there it fails where the
    # agent stands and elsewhere, so standing in the ball's way is not what keeps it from
    # holding, and there is nothing for the agent to find out by standing there
    rolls_under_free_floor = [
        (rule("stay", {(0, 0): "c", (-1, 0): " ", (0, -1): " "}, " "), 0.9),
        (rule("stay", {(0, 0): "x"}, "x"), 0.9)]
    belief = pong_belief("""
        oooooo
        oxc  o
        oooooo""", (1, 1))
    predictor, start = predictor_and_start(belief, rolls_under_free_floor, "xc",
                                           encounter_curiosity=True)
    state = predictor.predict(start.cells, start.anchors, (), "stay")
    assert state is None or state.certainty == 1.0
    # with free floor above the ball, the agent alone stands in the rule's way
    belief = Belief((4, 6), Codebook())
    seen(belief, """
        oooooo
        o    o
        oxc  o
        oooooo""", (2, 1))
    predictor, start = predictor_and_start(belief, rolls_under_free_floor, "xc",
                                           encounter_curiosity=True)
    state = predictor.predict(start.cells, start.anchors, (), "stay")
    assert state.certainty == pytest.approx(2 / 3)


def test_a_ball_rolling_into_something_else_leaves_the_agent_sure():
    belief = pong_belief("""
        oooooo
        o  c o
        oxoooo""", (2, 1))
    belief.codebook.code("x")
    predictor, state = predictor_and_start(belief, BALL_ROLLS, "xc", encounter_curiosity=True)
    certainties = []
    for _ in range(2):  # on to the wall, past the agent below its path
        state = predictor.predict(state.cells, state.anchors, (), "stay")
        certainties.append(state.certainty)
    assert belief.rows(state.cells)[1] == "oc   o"
    # what rolling into the wall does is unsure too, but the agent does not stand in it
    into_wall = predictor.predict(state.cells, state.anchors, (), "stay", explain=True)
    assert any(score < 1.0 for _, score in into_wall.applied.values())
    assert certainties + [into_wall.certainty] == [1.0, 1.0, 1.0]


# --- paid shortcuts ------------------------------------------------------------------------


CORRIDOR = rows("""
    oooooo
    ox   o
    oooooo""")


def corridor_agent(config: AgentConfig = AgentConfig()) -> NaceAgent:
    spec = EnvSpec("corridor", MOVES, ("score",), (3, 6), (6, 3), True, True, None)
    agent = NaceAgent(spec, config, seed=0)
    agent.start(Observation(CORRIDOR, (0, 0), (1, 1), (0,), 0, False))
    return agent


def take(agent: NaceAgent, score: int, reward: int, episode_end: bool = False,
         timed_out: bool = False) -> None:
    agent.decide()
    agent.learn(Observation(CORRIDOR, (0, 0), (1, 1), (score,), reward, episode_end,
                            timed_out=timed_out))


@pytest.mark.parametrize("skip", [True, False])
def test_a_step_the_environment_did_only_part_of_weighs_no_rule(skip):
    """A move that only turned (MiniGrid's, where the way was not seen yet) left the agent
    where it was, and cost nothing: taken for what the move does, it says that walking into
    the wall beside it costs nothing, against the rule that it loses a point. With
    ``skip_unfinished`` it weighs no rule."""
    agent = corridor_agent(AgentConfig(skip_unfinished=skip))
    losing = Rule("left", (), ((0, -1, "o"), (0, 0, "x")), "x", -1, ())  # into the wall
    agent.knowledge.rules[losing] = Evidence(5, 0)
    agent.take("left")  # only turned: nothing happened, the score stays
    agent.learn(Observation(CORRIDOR, (0, 0), (1, 1), (0,), 0, False, unfinished=True))
    evidence = agent.knowledge.rules[losing]
    assert (evidence.positive, evidence.negative) == ((5, 0) if skip else (5, 1))


def test_a_point_of_loss_is_priced_by_the_reward_rate_over_the_horizon():
    agent = corridor_agent(AgentConfig(horizon=50))
    take(agent, 0, 0)
    assert agent.loss_steps() == 0.0  # nothing gained yet: no loss is worth paying
    for score in (1, 2):
        take(agent, score, 1)
    take(agent, 1, -1)  # 1 point net in 4 steps
    assert agent.loss_steps() == pytest.approx(1 / (0.25 * 0.25 * 50))
    off = corridor_agent(AgentConfig(paid_shortcuts=False))
    take(off, 1, 1)
    assert off.loss_steps() == 0.0


def test_no_loss_is_paid_for_once_a_loss_has_ended_an_episode():
    """Lava: a loss that ends the episode leaves no trip to shorten."""
    agent = corridor_agent()
    take(agent, 1, 1)
    assert agent.loss_steps() > 0.0
    take(agent, 0, -1, episode_end=True)
    assert agent.knowledge.losses_end_episodes
    agent.start(Observation(CORRIDOR, (0, 0), (1, 1), (0,), 0, False))
    for score in range(1, 5):
        take(agent, score, 1)
    assert agent.loss_steps() == 0.0


def test_a_loss_on_the_step_the_time_ran_out_does_not_count_as_ending_the_episode():
    agent = corridor_agent()
    take(agent, 1, 1)
    take(agent, 0, -1, episode_end=True, timed_out=True)
    assert not agent.knowledge.losses_end_episodes
    agent.start(Observation(CORRIDOR, (0, 0), (1, 1), (0,), 0, False))
    take(agent, 1, 1)
    assert agent.loss_steps() > 0.0


# --- exploring after a gain, and keeping to a plan ------------------------------------------


def turned_four(action_rules: list[Rule]) -> list[Rule]:
    """Rules for moving right, and the same turned to the other three moves."""
    made = []
    for r in action_rules:
        for _ in range(4):
            made.append(r)
            r = r.rotated()
    return made


KNOWN_MOVES = turned_four([
    rule("right", {(0, 0): "x", (1, 0): " "}, " "), rule("right", {(-1, 0): "x", (0, 0): " "}, "x"),
    rule("right", {(0, 0): "x", (1, 0): "o"}, "x"), rule("right", {(-1, 0): "x", (0, 0): "o"}, "o"),
    rule("right", {(0, 0): "x", (1, 0): "f"}, " ", 1),
    rule("right", {(-1, 0): "x", (0, 0): "f"}, "x", 1)])


def knowing_agent(text: str, config: AgentConfig = AgentConfig()) -> NaceAgent:
    """An agent that sees the whole map and already knows how it moves, is blocked and eats."""
    window = rows(text)
    agent_at = next((r, c) for r, row in enumerate(window) for c, g in enumerate(row) if g == "x")
    spec = EnvSpec("room", MOVES, ("score",), (len(window), len(window[0])),
                   (len(window[0]), len(window)), True, True, None)
    agent = NaceAgent(spec, config, seed=0)
    agent.start(Observation(window, (0, 0), agent_at, (0,), 0, False))
    for known in KNOWN_MOVES:  # beyond doubt, so that none is left out at random after a
        agent.knowledge.rules[known] = Evidence(10**6, 0)  # step that changed nothing
    return agent


@pytest.mark.parametrize("stale_after_gain, first", [(True, "right"), (False, "left")])
def test_after_a_gain_the_agent_explores_the_nearest_cell_not_seen_since(stale_after_gain,
                                                                          first):
    agent = knowing_agent("""
        ooooooooooo
        o    xf   o
        ooooooooooo""", AgentConfig(stale_after_gain=stale_after_gain))
    assert agent.decide().action == "right"  # the food
    agent.learn(Observation(rows("""
        ooooooooooo
        o     x   o
        ooooooooooo"""), (0, 0), (1, 6), (1,), 1, False))
    now = agent.belief.time
    # what the agent has seen and when: the far left end long ago, two cells to the right
    # just before the food was eaten (the new food may be in either), the rest just now
    agent.belief.last_seen[:] = now
    agent.belief.last_seen[1, 1] = 0
    agent.belief.last_seen[1, 8] = now - 1
    decision = agent.decide()
    assert decision.behaviour == "EXPLORE" and decision.action == first


def test_the_agent_keeps_to_its_plan_while_it_gets_there_no_later_than_a_new_one():
    text = """
        oooooo
        ox   o
        o  f o
        oooooo"""
    agent = knowing_agent(text)
    fresh = agent.decide()
    assert fresh.behaviour == "ACHIEVE" and fresh.plan == ("right", "right", "down")
    # a plan made a step ago whose rest is as short: it is kept
    for rest, first in [(("down", "right", "right"), "down"),
                        (("right", "down", "right"), "right"),
                        # longer than the new plan, or not getting there: the new plan
                        (("down", "right", "up", "right", "down"), "right"),
                        (("down", "down", "right"), "right")]:
        agent = knowing_agent(text)
        agent.last_decision = dataclasses.replace(fresh, plan=("up",) + rest)
        decision = agent.decide()
        assert decision.behaviour == "ACHIEVE"
        assert decision.plan == (rest if first == rest[0] else fresh.plan), rest
        assert decision.action == first


def _decisions(level: str, seed: int, steps: int, config: AgentConfig) -> list:
    from nace_cli.runner import AgentRun
    from nace_cli.targets import new_agent, open_target

    target = open_target(level)
    stepper = AgentRun(target.env, new_agent(target, config, seed), seed)
    return [stepper.step().decision for _ in range(steps)]


def test_a_plan_whose_premises_hold_is_followed_without_searching_and_changes_nothing():
    """On the cup level the world keeps still: most steps go as foreseen, and then the rest of
    the last plan is taken with no search; it is the plan the search would have found."""
    kept = _decisions("cup-on-table", 1, 150, AgentConfig())
    searched = _decisions("cup-on-table", 1, 150, AgentConfig(keep_unchanged_plans=False))
    assert [d.action for d in kept] == [d.action for d in searched]
    unsearched = [d for d in kept if d.states == 0 and len(d.plan) >= 1]
    assert len(unsearched) >= 50
    assert all(d.states > 0 for d in searched[1:] if d.behaviour != "BABBLE")
    # a kept plan is the rest of the one before it
    for before, after in zip(kept, kept[1:]):
        if after.states == 0 and after.behaviour != "BABBLE":
            assert after.plan == before.plan[1:]


def test_exploring_stops_at_a_place_none_could_displace_where_nothing_else_is_there():
    """On food, once the food is eaten, the agent explores: it goes to the place seen longest
    ago, and searches again when that place comes into view. Where the search before found
    nothing but places to explore and nothing has changed since, the search stops at the
    first place as stale as any can be: the same plans, for a fraction of the states."""
    brief = _decisions("food", 1, 300, AgentConfig())
    whole = _decisions("food", 1, 300, AgentConfig(brief_exploring=False))
    assert [d.action for d in brief] == [d.action for d in whole]
    assert [d.plan for d in brief] == [d.plan for d in whole]
    exploring = [(b.states, w.states) for b, w in zip(brief, whole)
                 if w.behaviour == "EXPLORE" and w.states > 0]
    assert len(exploring) >= 50
    assert sum(b for b, _ in exploring) * 3 < sum(w for _, w in exploring)
    assert all(b <= w for b, w in exploring)


def test_exploring_is_not_cut_short_where_the_world_moves_by_itself():
    """On pong the ball rolls by itself: a search one step later reaches one step further
    into its way, and can find a catch the last search could not, so exploring searches go
    on to the end there. Without that condition, seed 1 departs at step 227."""
    brief = _decisions("pong", 1, 300, AgentConfig())
    whole = _decisions("pong", 1, 300, AgentConfig(brief_exploring=False))
    assert [d.action for d in brief] == [d.action for d in whole]
    assert [d.states for d in brief] == [d.states for d in whole]


def test_where_the_cat_walks_a_search_with_an_experiment_stops_at_the_end_of_a_depth():
    """Food with the cat, seed 1: the cat's rules foresee the world move by itself, and the
    agent's foresee food to eat, so before ``brief_in_moving_worlds`` every curious search
    ran to its 8,000 states looking for a gain, most of them the cat's every way. With it
    such a search ends with the depth it was in once it has an experiment and
    ``curious_states`` states: a third of the states in 120 steps, no search to the budget,
    and the same food eaten at the same steps."""
    from nace_cli.runner import AgentRun
    from nace_cli.targets import new_agent, open_target

    def run(on: bool) -> list:
        target = open_target("food-with-cat")
        config = AgentConfig(brief_in_moving_worlds=on)
        stepper = AgentRun(target.env, new_agent(target, config, 1), 1)
        return [stepper.step() for _ in range(120)]

    brief, whole = run(True), run(False)
    assert [i for i, s in enumerate(brief) if s.outcome.reward > 0] == \
        [i for i, s in enumerate(whole) if s.outcome.reward > 0]
    assert sum(s.outcome.reward for s in brief) >= 8
    assert max(s.decision.states for s in whole) > AgentConfig().max_states
    assert max(s.decision.states for s in brief) < AgentConfig().max_states
    assert sum(s.decision.states for s in brief) * 2 < sum(s.decision.states for s in whole)


# --- learning from no change ---------------------------------------------------------------


@pytest.mark.parametrize("on", [True, False])
def test_an_action_without_a_rule_is_learned_from_even_when_nothing_changes(on):
    """Putting something down against a wall changes nothing; without a lesson from that, the
    action stays unknown and a plan can never count on it."""
    spec = EnvSpec("corridor", MOVES + ("drop-left",), ("score", "carrying"), (3, 6), (6, 3),
                   True, True, None)
    agent = NaceAgent(spec, AgentConfig(learn_no_change=on), seed=0)
    agent.start(Observation(CORRIDOR, (0, 0), (1, 1), (0, 1), 0, False))
    agent.take("drop-left")
    agent.learn(Observation(CORRIDOR, (0, 0), (1, 1), (0, 1), 0, False))
    learned = {r for r in agent.knowledge.rules if r.action.startswith("drop-")}
    if not on:
        assert not learned
        return
    wall_stays = Rule("drop-left", (1,), ((0, 0, "o"), (0, 1, "x")), "o", 0, (1,))
    assert wall_stays in learned
    assert {r.action for r in learned} == {"drop-left"}  # no rotations: only one drop action
    assert agent.predictor().knows("drop-left", (1,))
    agent.take("left")  # a move into the wall: moves learn from what they change, as before
    agent.learn(Observation(CORRIDOR, (0, 0), (1, 1), (0, 1), 0, False))
    assert not any(r.action == "left" for r in agent.knowledge.rules)


SOKOBAN_ROOM = """name: two boxes
episode-length: 300
ends-when-gone: box
map:
oooooooooooo
o          o
o o= #     o
o=# o x o  o
o          o
oo         o
oooooooooooo
"""


def sokoban_run(recall: bool, steps: int):
    from nace_cli.runner import prepare, run
    from nace_cli.world.level import parse_level
    env, agent = prepare(parse_level(SOKOBAN_ROOM), AgentConfig(recall_layouts=recall), 1)
    return agent, run(env, agent, steps, seed=1)


def test_an_episode_that_begins_as_the_last_did_begins_with_the_map_the_last_first_saw():
    """Both boxes placed, the room is laid out anew, and the agent's view at the start is the
    same as before: it believes the rest of the room is as it first saw it last time, and
    goes for the boxes instead of looking for them again."""
    recalling, result = sokoban_run(True, 300)
    forgetting, plain = sokoban_run(False, 300)
    # (18 rooms against 10, 35 boxes against 18, when measured)
    assert result.episodes >= plain.episodes + 5 and result.score >= 1.5 * plain.score
    assert result.behaviours["CURIOUS"] < plain.behaviours["CURIOUS"] / 2
    # an episode's first view showed only part of the room; the rest is remembered
    begun = recalling._first_sight
    assert (begun.time >= 0).sum() > recalling.belief.seen_now.sum()


def test_only_an_episode_that_begins_as_the_last_did_begins_with_its_map():
    spec = EnvSpec("room", MOVES, ("score",), (3, 5), (3, 3), True, True, None)
    agent = NaceAgent(spec, AgentConfig(), seed=1)

    def begin(window: tuple[str, ...], at: tuple[int, int]):
        agent.start(Observation(window, (0, 0), at, (0,), 0, False))

    begin(("ooo", "ox ", "o  "), (1, 1))
    agent.learn(Observation(("oooo", " x  ", "    "), (0, 1), (1, 2), (0,), 0, False))
    assert agent.belief.rows() == ["ooooo", "o x  ", "o    "]
    begin(("ooo", "ox ", "o  "), (1, 1))  # as before: the cells seen next are believed too
    assert agent.belief.rows() == ["ooooo", "ox   ", "o    "]
    assert agent.belief.last_seen[0, 4] == 2  # seen then, not now
    # a recalled cell seen to hold something else: another layout, the rest is unknown again
    agent.learn(Observation(("ooo", " xo", "   "), (0, 1), (1, 2), (0,), 0, False))
    assert agent.belief.rows() == ["oooo.", "o xo.", "o   ."]
    begin(("ooo", "ox ", "o  "), (1, 1))  # and is not recalled at the next such start
    assert agent.belief.rows() == ["ooo..", "ox ..", "o  .."]
    agent.learn(Observation(("oooo", " x  ", "    "), (0, 1), (1, 2), (0,), 0, False))
    begin(("ooo", "o x", "o  "), (1, 2))  # another start
    assert agent.belief.rows() == ["ooo..", "o x..", "o  .."]


@pytest.mark.parametrize("skip", [True, False])
def test_a_step_the_time_ran_out_on_teaches_nothing(skip):
    """A MiniGrid move whose turn takes the episode's last timestep never steps forward: the
    step looks like a move that does nothing, and is not one."""
    spec = EnvSpec("room", MOVES, ("score",), (3, 6), (3, 6), True, True, None)
    agent = NaceAgent(spec, AgentConfig(skip_cut_short=skip), seed=1)
    agent.start(Observation(("oooooo", "ox   o", "oooooo"), (0, 0), (1, 1), (0,), 0, False))
    agent.decide()
    agent.take("right")
    agent.learn(Observation(("oooooo", "o x  o", "oooooo"), (0, 0), (1, 2), (0,), 0, False))
    learned = {rule: (e.positive, e.negative) for rule, e in agent.knowledge.rules.items()}
    assert learned
    agent.decide()
    agent.take("right")
    agent.learn(Observation(("oooooo", "o x  o", "oooooo"), (0, 0), (1, 2), (0,), 0, True,
                            timed_out=True))
    after = {rule: (e.positive, e.negative) for rule, e in agent.knowledge.rules.items()}
    assert (after == learned) is skip


FENCED = rows("""
    oooo
    oxFo
    oooo""")


def test_a_step_without_a_plan_takes_none_of_the_actions_foreseen_to_lose():
    """With nothing to gain and nothing to find out, the agent babbles: with
    ``safe_babble`` it picks among the actions its rules foresee no loss of (the walls, which
    change nothing), never the step into the fence; the paper's agent picks among all."""
    spec = EnvSpec("fenced", MOVES, ("score",), (3, 4), (4, 3), True, True, None)
    shock = rule("right", {(0, 0): "x", (1, 0): "F"}, "x", reward=-1)
    walls = [rule(action, {(0, 0): "x", way: "o"}, "x")
             for action, way in (("left", (-1, 0)), ("up", (0, -1)), ("down", (0, 1)))]

    def babbled(config: AgentConfig) -> set[str]:
        chosen = set()
        for seed in range(30):
            agent = NaceAgent(spec, config, seed=seed)
            agent.start(Observation(FENCED, (0, 0), (1, 1), (0,), 0, False))
            agent.knowledge.rules = {r: Evidence(9, 0) for r in (shock, *walls)}
            decision = agent.decide()
            assert decision.behaviour == "BABBLE"
            chosen.add(decision.action)
        return chosen

    assert babbled(AgentConfig()) == {"left", "up", "down"}
    assert babbled(AgentConfig(safe_babble=False)) == {"left", "up", "down", "right"}


def test_where_every_action_is_foreseen_to_lose_the_agent_tries_the_least_established_loss():
    """Boxed in by walls that hurt, where three of them have hurt many times and the fourth
    once (an obstacle may have walked in): with ``weakest_loss_babble`` the agent tries the
    one seen once, the only way to find out whether it was a coincidence; without, any."""
    spec = EnvSpec("boxed", MOVES, ("score",), (3, 3), (3, 3), True, True, None)
    boxed = rows("""
        ooo
        oxo
        ooo""")
    hurts = {action: rule(action, {(0, 0): "x", way: "o"}, "x", reward=-1)
             for action, way in (("left", (-1, 0)), ("right", (1, 0)), ("up", (0, -1)),
                                 ("down", (0, 1)))}

    def babbled(config: AgentConfig) -> set[str]:
        chosen = set()
        for seed in range(30):
            agent = NaceAgent(spec, config, seed=seed)
            agent.start(Observation(boxed, (0, 0), (1, 1), (0,), 0, False))
            agent.knowledge.rules = {hurt: Evidence(1 if action == "down" else 9, 0)
                                     for action, hurt in hurts.items()}
            decision = agent.decide()
            assert decision.behaviour == "BABBLE" and decision.expected.avoided
            chosen.add(decision.action)
        return chosen

    assert babbled(AgentConfig()) == {"down"}
    assert babbled(AgentConfig(weakest_loss_babble=False)) == {"left", "right", "up", "down"}


@pytest.mark.parametrize("recall", [False, True])
def test_cells_the_same_at_the_start_of_every_episode_are_believed_in_the_next(recall):
    """Two episodes begin with the wall on the left in view and, beside it, a ball in one and
    floor in the other. A third begins looking the other way: with ``recall_constants`` it
    believes the wall it cannot see, and nothing of the cell that held the ball once."""
    spec = EnvSpec("room", MOVES, ("score",), (3, 6), (4, 3), True, True, None)
    agent = NaceAgent(spec, AgentConfig(recall_constants=recall), seed=0)
    for window in ("""
            oooo
            obx
            oooo""", """
            oooo
            o x
            oooo"""):
        agent.start(Observation(rows(window), (0, 0), (1, 2), (0,), 0, False))
    agent.start(Observation(rows("""
        oooo
        x  o
        oooo"""), (0, 2), (1, 2), (0,), 0, False))
    believed = agent.belief.rows()
    if recall:
        assert [row[:2] for row in believed] == ["oo", "o.", "oo"]
    else:
        assert [row[:2] for row in believed] == ["..", "..", ".."]
    assert [row[2:] for row in believed] == ["oooo", "x  o", "oooo"]
