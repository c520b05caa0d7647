"""Units of the agent's reasoning: evidence, rules and their notation, rule induction from
hand-drawn steps, choosing usable rules, prediction and planning on tiny hand-drawn maps.

Offsets in these tests are written as the paper writes them, ``(dx, dy)``: ``dx`` is the column
offset (grows to the right), ``dy`` the row offset (grows downwards). ``Rule`` keeps them as
``(drow, dcol, glyph)``; the helper ``rule`` below does the conversion in one place.
"""

from __future__ import annotations

import os
import textwrap
from collections import deque
from typing import Optional

import numpy as np
import pytest

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.agent.hypothesizer import Knowledge
from nace_cli.agent.planner import Plan, search
from nace_cli.agent.predictor import Prediction, Predictor
from nace_cli.agent.rules import Evidence, Rule
from nace_cli.agent.state import PAD, Belief, Codebook
from nace_cli.world.env import EnvSpec, Observation

MOVES4 = ("left", "right", "up", "down")


def art(text: str) -> list[str]:
    """The rows of a frame drawn in a triple-quoted string, padded to a rectangle."""
    lines = textwrap.dedent(text).strip("\n").split("\n")
    width = max(len(line.rstrip()) for line in lines)
    return [line.rstrip().ljust(width) for line in lines]


def rule(action: str, cells: dict[tuple[int, int], str], result: str, reward: int = 0,
         inventory: tuple[int, ...] = (), inventory_after: Optional[tuple[int, ...]] = None,
         where: Optional[tuple[int, int]] = None) -> Rule:
    """A rule from ``{(dx, dy): glyph}`` preconditions."""
    conditions = tuple(sorted((dy, dx, glyph) for (dx, dy), glyph in cells.items()))
    return Rule(action, inventory, conditions, result, reward,
                inventory if inventory_after is None else inventory_after, where)


def all_turns(r: Rule) -> list[Rule]:
    """The rule and its three quarter turns."""
    out = [r]
    for _ in range(3):
        out.append(out[-1].rotated())
    return out


def notations(rules) -> set[str]:
    return {r.notation() for r in rules}


# --- evidence ------------------------------------------------------------------------------


@pytest.mark.parametrize("positive, negative, frequency, confidence, expectation", [
    (1, 0, 1.0, 1 / 2, 0.75),
    (3, 1, 0.75, 4 / 5, 0.7),
    (1, 3, 0.25, 4 / 5, 0.3),
    (2, 2, 0.5, 4 / 5, 0.5),
    (9, 0, 1.0, 9 / 10, 0.95),
    (0, 0, 0.5, 0.0, 0.5),
])
def test_evidence_truth_values(positive, negative, frequency, confidence, expectation):
    evidence = Evidence(positive, negative)
    assert evidence.total == positive + negative
    assert evidence.frequency == pytest.approx(frequency)
    assert evidence.confidence == pytest.approx(confidence)
    assert evidence.expectation == pytest.approx(expectation)
    # the definitions themselves: c = w / (w + 1), e = (f - 1/2) c + 1/2
    w = positive + negative
    assert evidence.confidence == pytest.approx(w / (w + 1))
    assert evidence.expectation == pytest.approx((frequency - 0.5) * confidence + 0.5)


def test_new_evidence_is_one_positive_observation():
    evidence = Evidence()
    assert (evidence.positive, evidence.negative) == (1, 0)
    assert evidence.expectation == pytest.approx(0.75)


def test_evidence_below_the_cap_just_counts():
    cap = AgentConfig().evidence_cap
    assert cap == 20
    evidence = Evidence(5, 5)
    evidence.add(False, cap)
    assert (evidence.positive, evidence.negative) == (5, 6)
    evidence.add(True, cap)
    assert (evidence.positive, evidence.negative) == (6, 6)


@pytest.mark.parametrize("start, positive, after", [
    ((19, 0), True, (20, 0)),    # reaching the cap still counts
    ((20, 0), True, (20, 0)),    # at the cap with nothing to replace: no change
    ((15, 5), True, (16, 4)),    # a positive replaces a negative
    ((15, 5), False, (14, 6)),   # a negative replaces a positive
    ((0, 20), True, (1, 19)),
    ((20, 0), False, (19, 1)),
    ((0, 20), False, (0, 20)),
])
def test_evidence_at_the_cap_replaces_the_other_sign(start, positive, after):
    cap = AgentConfig().evidence_cap
    evidence = Evidence(*start)
    evidence.add(positive, cap)
    assert (evidence.positive, evidence.negative) == after
    assert evidence.total <= cap


def test_capped_evidence_can_be_unlearned():
    """A rule confirmed a hundred times is refuted after a dozen failures, not a hundred."""
    cap = AgentConfig().evidence_cap
    evidence = Evidence()
    for _ in range(100):
        evidence.add(True, cap)
    assert (evidence.positive, evidence.negative) == (20, 0)
    for _ in range(10):
        evidence.add(False, cap)
    assert (evidence.positive, evidence.negative) == (10, 10)
    assert evidence.expectation == pytest.approx(0.5)
    evidence.add(False, cap)
    assert (evidence.positive, evidence.negative) == (9, 11)
    assert evidence.expectation < 0.5
    for _ in range(50):
        evidence.add(False, cap)
    assert (evidence.positive, evidence.negative) == (0, 20)


# --- rules: rotation and notation ---------------------------------------------------------

STEP_RIGHT = rule("right", {(-1, 0): "x", (0, 0): " "}, "x")
"""The paper's 'agent interacting with empty space': the cell ahead becomes the agent."""
LEAVE_RIGHT = rule("right", {(0, 0): "x", (1, 0): " "}, " ")
"""The paper's 'empty space interacting with agent': the agent's cell becomes free."""


def test_notation_is_the_papers_with_dx_as_the_column_offset():
    assert STEP_RIGHT.conditions == ((0, -1, "x"), (0, 0, " "))  # (drow, dcol, glyph)
    assert STEP_RIGHT.notation() == \
        "<(v=[], c[-1, 0]='x', c[ 0, 0]=' ', ^right) => (v=[], c[ 0, 0]='x', R(r)=0)>"
    assert LEAVE_RIGHT.notation() == \
        "<(v=[], c[ 0, 0]='x', c[ 1, 0]=' ', ^right) => (v=[], c[ 0, 0]=' ', R(r)=0)>"
    below = Rule("down", (), ((0, 0, "x"), (1, 0, "o")), "x", 0, ())  # wall one row below
    assert below.notation() == \
        "<(v=[], c[ 0, 0]='x', c[ 0, 1]='o', ^down) => (v=[], c[ 0, 0]='x', R(r)=0)>"


def test_notation_with_inventory_reward_and_place():
    door = rule("right", {(-1, 0): "x", (0, 0): "D"}, "x", inventory=(1, 0),
                inventory_after=(0, 0))
    assert door.notation() == \
        "<(v=[1,0], c[-1, 0]='x', c[ 0, 0]='D', ^right) => (v=[0,0], c[ 0, 0]='x', R(r)=0)>"
    food = rule("up", {(0, 0): "f", (0, 1): "x"}, "x", reward=1)
    assert food.notation() == \
        "<(v=[], c[ 0, 0]='f', c[ 0, 1]='x', ^up) => (v=[], c[ 0, 0]='x', R(r)=1)>"
    fence = rule("left", {(0, 0): "z", (1, 0): "x"}, "x", reward=-1)
    assert fence.notation().endswith("R(r)=-1)>")
    placed = rule("right", {(-1, 0): "x", (0, 0): " "}, "x", where=(2, 5))  # row 2, column 5
    assert placed.notation() == \
        "<(v=[], c[-1, 0]='x', c[ 0, 0]=' ', at(5,2), ^right) => (v=[], c[ 0, 0]='x', R(r)=0)>"


def test_notation_orders_preconditions_by_dx_then_dy():
    r = rule("right", {(0, 0): " ", (-2, 0): "o", (-1, 0): "x"}, "x")
    text = r.notation()
    assert text.index("c[-2, 0]") < text.index("c[-1, 0]") < text.index("c[ 0, 0]")


def test_four_quarter_turns_give_back_the_rule():
    for r in (STEP_RIGHT, LEAVE_RIGHT, rule("up", {(0, 0): "x", (0, -2): "o", (0, -1): "#"}, "x")):
        turns = all_turns(r)
        assert turns[3].rotated() == r
        assert len(set(turns)) == 4


def test_turns_go_right_down_left_up():
    assert [r.action for r in all_turns(STEP_RIGHT)] == ["right", "down", "left", "up"]
    assert STEP_RIGHT.rotated().rotated().rotated().rotated().action == "right"
    assert rule("up", {(0, 0): "x", (0, 1): " "}, " ").rotated().action == "right"


def test_offsets_turn_with_the_action():
    """Whatever stands behind the agent as it moves stays behind it after the turn."""
    far = rule("right", {(0, 0): "x", (2, 0): "o"}, "x", reward=3, inventory=(1,),
               inventory_after=(2,))
    expected_offsets = [(2, 0), (0, 2), (-2, 0), (0, -2)]  # (dx, dy): ahead of a right, down,
    for turned, (dx, dy) in zip(all_turns(far), expected_offsets):  # left and up move
        assert set(turned.conditions) == {(0, 0, "x"), (dy, dx, "o")}
        assert (turned.result, turned.reward, turned.inventory, turned.inventory_after) == \
            ("x", 3, (1,), (2,))
    assert notations(all_turns(STEP_RIGHT)) == {
        "<(v=[], c[-1, 0]='x', c[ 0, 0]=' ', ^right) => (v=[], c[ 0, 0]='x', R(r)=0)>",
        "<(v=[], c[ 0,-1]='x', c[ 0, 0]=' ', ^down) => (v=[], c[ 0, 0]='x', R(r)=0)>",
        "<(v=[], c[ 0, 0]=' ', c[ 1, 0]='x', ^left) => (v=[], c[ 0, 0]='x', R(r)=0)>",
        "<(v=[], c[ 0, 0]=' ', c[ 0, 1]='x', ^up) => (v=[], c[ 0, 0]='x', R(r)=0)>",
    }


def test_on_axis_and_no_change():
    assert STEP_RIGHT.on_axis() and STEP_RIGHT.rotated().on_axis()
    assert not rule("right", {(0, 0): "x", (0, 1): "o"}, "x").on_axis()
    assert not rule("up", {(0, 0): "x", (1, 0): "o"}, "x").on_axis()
    assert rule("right", {(0, 0): "x", (1, 0): "o"}, "x").is_no_change()
    assert not STEP_RIGHT.is_no_change()
    assert not rule("right", {(0, 0): "x", (1, 0): "o"}, "x", reward=1).is_no_change()


# --- rule induction, through a scripted environment ----------------------------------------


class ScriptedEnv:
    """An environment that shows hand-drawn frames one after the other, whatever the action;
    the whole map is in view."""

    def __init__(self, frames: list[str], symmetric: bool = True,
                 scores: Optional[list[int]] = None, actions: tuple[str, ...] = MOVES4) -> None:
        self.frames = [art(frame) for frame in frames]
        height, width = len(self.frames[0]), len(self.frames[0][0])
        self.scores = scores or [0] * len(self.frames)
        self.spec = EnvSpec(name="scripted", actions=actions, value_names=("score",),
                            map_shape=(height, width), view=(width, height),
                            symmetric=symmetric, action_independent=True, objective=None)
        self.time = 0
        self.actions: list[str] = []

    def _observe(self) -> Observation:
        rows = self.frames[self.time]
        agent = next((r, c) for r, row in enumerate(rows) for c, g in enumerate(row) if g == "x")
        reward = self.scores[self.time] - (self.scores[self.time - 1] if self.time else 0)
        return Observation(tuple(rows), (0, 0), agent, (self.scores[self.time],), reward, False)

    def reset(self, seed: Optional[int] = None) -> Observation:
        self.time = 0
        return self._observe()

    def step(self, action: str) -> Observation:
        self.actions.append(action)
        self.time += 1
        return self._observe()


class ScriptedAgent(NaceAgent):
    """The real agent, except that the action it takes is given (its planning, prediction and
    learning run as always; only the choice among the planner's answers is replaced)."""

    forced: deque

    def _choose(self, found, predictor):
        action = self.forced.popleft()
        return "SCRIPTED", Plan((action,), None, 0.0)


def drive(frames: list[str], actions: str, symmetric: bool = True,
          scores: Optional[list[int]] = None,
          config: AgentConfig = AgentConfig()) -> ScriptedAgent:
    env = ScriptedEnv(frames, symmetric=symmetric, scores=scores)
    agent = ScriptedAgent(env.spec, config, seed=0)
    agent.forced = deque(actions.split())
    agent.start(env.reset(0))
    for action in actions.split():
        decision = agent.decide()
        assert decision.action == action
        agent.learn(env.step(decision.action))
    assert env.actions == actions.split()
    return agent


CORRIDOR = [
    """
    oooooo
    ox   o
    oooooo
    """, """
    oooooo
    o x  o
    oooooo
    """, """
    oooooo
    o  x o
    oooooo
    """, """
    oooooo
    o   xo
    oooooo
    """, """
    oooooo
    o   xo
    oooooo
    """,
]

MOVE_RULES = notations(all_turns(STEP_RIGHT) + all_turns(LEAVE_RIGHT))
"""Appendix G: agent interacting with empty space, and empty space with the agent."""
WALL_RULES = notations(
    all_turns(rule("right", {(0, 0): "x", (1, 0): "o"}, "x"))       # agent stays
    + all_turns(rule("right", {(-1, 0): "x", (0, 0): "o"}, "o")))   # wall stays
"""Appendix G: agent interacting with wall, and wall with the agent."""


def test_one_step_into_free_space_teaches_moving_in_all_four_directions():
    agent = drive(CORRIDOR[:2], "right")
    assert agent.focus.value == "x"
    learned = agent.knowledge.rules
    assert notations(learned) == MOVE_RULES
    assert len(learned) == 8
    # the observed rules and their derived variants start with one positive observation each
    assert all((e.positive, e.negative) == (1, 0) for e in learned.values())
    assert "<(v=[], c[-1, 0]='x', c[ 0, 0]=' ', ^right) => (v=[], c[ 0, 0]='x', R(r)=0)>" \
        in notations(learned)
    assert "<(v=[], c[ 0, 0]='x', c[ 1, 0]=' ', ^right) => (v=[], c[ 0, 0]=' ', R(r)=0)>" \
        in notations(learned)


@pytest.mark.parametrize("shared", [True, False])
def test_moving_on_gives_positive_evidence_to_the_move_rules(shared):
    agent = drive(CORRIDOR[:4], "right right right",
                  config=AgentConfig(shared_turns=shared))
    learned = agent.knowledge.rules
    assert notations(learned) == MOVE_RULES
    assert learned[STEP_RIGHT].positive == 3 and learned[STEP_RIGHT].negative == 0
    assert learned[LEAVE_RIGHT].positive == 3 and learned[LEAVE_RIGHT].negative == 0
    # the quarter turns are the same claim: with shared turns they are weighed with it
    for variant in (STEP_RIGHT.rotated(), LEAVE_RIGHT.rotated().rotated()):
        assert learned[variant].positive == (3 if shared else 1)


def test_a_rule_refuted_going_one_way_is_refuted_for_every_way():
    # leaving a doorway leaves the door: "moving right, the agent's cell becomes a door" and
    # its quarter turns; walking on over the floor refutes it, and, shared, its turns too
    frames = ["""
        oooooooo
        ox     o
        oooooooo
        """, """
        oooooooo
        o x    o
        oooooooo
        """, """
        oooooooo
        o  x   o
        oooooooo
        """]
    door = rule("right", {(0, 0): "x", (1, 0): " "}, "d")
    turns = [door, door.rotated(), door.rotated().rotated(), door.rotated().rotated().rotated()]
    for shared in (True, False):
        env = ScriptedEnv(frames)
        agent = ScriptedAgent(env.spec, AgentConfig(shared_turns=shared), seed=0)
        for variant in turns:
            agent.knowledge.add(variant, observed=False)
        agent.forced = deque(["right", "right"])
        agent.start(env.reset(0))
        for _ in range(2):
            agent.learn(env.step(agent.decide().action))
        negatives = [agent.knowledge.rules.get(v, agent.knowledge.forgotten.get(v)).negative
                     for v in turns]
        assert negatives[0] == 2
        assert negatives[1:] == ([2, 2, 2] if shared else [0, 0, 0])


def learned_predictor(agent: NaceAgent) -> tuple[Predictor, Prediction]:
    """A predictor with every rule the agent holds (``agent.predictor()`` may drop rules at
    random after a step that changed nothing)."""
    codes = agent.codebook.codes
    rules = [(r, e.expectation) for r, e in sorted(agent.knowledge.rules.items())]
    predictor = Predictor(rules, codes, agent.belief.padded_width,
                          [codes[g] for g in agent.focus.members if g in codes],
                          where=agent.belief.flat, self_code=codes[agent.focus.value])
    return predictor, agent.present(predictor)


def test_prediction_after_learning_a_move():
    agent = drive(CORRIDOR[:2], "right")
    predictor, start = learned_predictor(agent)
    right = predictor.predict(start.cells, start.anchors, start.inventory, "right")
    assert agent.rows_of(right) == art(CORRIDOR[2])
    assert right.certainty == 1.0
    left = predictor.predict(start.cells, start.anchors, start.inventory, "left")
    assert agent.rows_of(left) == art(CORRIDOR[0])  # learned from a step right only
    assert left.certainty == 1.0


def test_bumping_into_a_wall_teaches_that_agent_and_wall_stay():
    agent = drive(CORRIDOR, "right right right right")
    learned = notations(agent.knowledge.rules)
    assert WALL_RULES <= learned
    assert "<(v=[], c[ 0, 0]='x', c[ 1, 0]='o', ^right) => (v=[], c[ 0, 0]='x', R(r)=0)>" \
        in learned
    assert "<(v=[], c[-1, 0]='x', c[ 0, 0]='o', ^right) => (v=[], c[ 0, 0]='o', R(r)=0)>" \
        in learned
    # "16 (minimum with walls and free space)"
    assert learned == MOVE_RULES | WALL_RULES


def test_after_the_bump_moving_into_the_wall_is_predicted_to_change_nothing():
    agent = drive(CORRIDOR, "right right right right")
    predictor, start = learned_predictor(agent)
    assert predictor.predict(start.cells, start.anchors, start.inventory, "right") is None
    left = predictor.predict(start.cells, start.anchors, start.inventory, "left")
    assert left is not None and left.certainty == 1.0
    assert agent.rows_of(left)[1] == "o  x o"


def test_without_symmetry_no_rotated_variants_are_made():
    agent = drive(CORRIDOR[:2], "right", symmetric=False)
    assert notations(agent.knowledge.rules) == notations([STEP_RIGHT, LEAVE_RIGHT])
    agent = drive(CORRIDOR, "right right right right", symmetric=False)
    assert {r.action for r in agent.knowledge.rules} == {"right"}
    assert len(agent.knowledge.rules) == 4


def test_eating_food_teaches_a_rewarded_rule_in_every_direction():
    frames = ["""
        oooooo
        oxf  o
        oooooo
        """, """
        oooooo
        o x  o
        oooooo
        """]
    agent = drive(frames, "right", scores=[0, 1])
    learned = notations(agent.knowledge.rules)
    eat = rule("right", {(-1, 0): "x", (0, 0): "f"}, "x", reward=1)
    assert notations(all_turns(eat)) <= learned
    assert "<(v=[], c[-1, 0]='x', c[ 0, 0]='f', ^right) => (v=[], c[ 0, 0]='x', R(r)=1)>" \
        in learned


# --- which rules are used ------------------------------------------------------------------


def test_usable_drops_rules_at_or_below_the_threshold():
    knowledge = Knowledge()
    strong = rule("right", {(-1, 0): "x", (0, 0): " "}, "x")
    even = rule("right", {(0, 0): "x", (1, 0): " "}, " ")
    weak = rule("left", {(1, 0): "x", (0, 0): " "}, "x")
    knowledge.rules = {strong: Evidence(1, 0), even: Evidence(2, 2), weak: Evidence(1, 3)}
    rng = np.random.default_rng(0)
    usable = dict(knowledge.usable(AgentConfig(), rng, nothing_happened=False))
    assert usable == {strong: pytest.approx(0.75)}
    # the threshold is exclusive: at 0.75, a rule with expectation 0.75 is dropped as well
    assert knowledge.usable(AgentConfig(threshold=0.75), rng, nothing_happened=False) == []
    usable = dict(knowledge.usable(AgentConfig(threshold=0.2), rng, nothing_happened=False))
    assert set(usable) == {strong, even, weak}


def test_usable_keeps_the_better_of_two_rules_with_the_same_cause():
    knowledge = Knowledge()
    moves = rule("right", {(-1, 0): "x", (0, 0): "u"}, "x")
    swaps = rule("right", {(-1, 0): "x", (0, 0): "u"}, "u")
    other = rule("right", {(0, 0): "x", (1, 0): "u"}, "u")
    assert moves.same_cause() == swaps.same_cause() != other.same_cause()
    knowledge.rules = {moves: Evidence(3, 1), swaps: Evidence(9, 0), other: Evidence(1, 0)}
    usable = dict(knowledge.usable(AgentConfig(), np.random.default_rng(0), False))
    assert usable == {swaps: pytest.approx(0.95), other: pytest.approx(0.75)}
    knowledge.rules = {moves: Evidence(9, 0), swaps: Evidence(3, 1)}
    usable = dict(knowledge.usable(AgentConfig(), np.random.default_rng(0), False))
    assert list(usable) == [moves]


def test_usable_numbers_each_rule_by_where_its_cause_first_stands():
    """``Knowledge.places``: for each rule given, the place among all the rules of the first
    rule of its cause let in (what orders them), so that a rule keeps its number while rules
    before it are left out."""
    knowledge = Knowledge()
    moves = rule("right", {(-1, 0): "x", (0, 0): "u"}, "x")
    walks = rule("right", {(-1, 0): "x", (0, 0): " "}, "x")
    swaps = rule("right", {(-1, 0): "x", (0, 0): "u"}, "u")
    knowledge.rules = {moves: Evidence(3, 1), walks: Evidence(1, 0), swaps: Evidence(9, 0)}
    config, rng = AgentConfig(), np.random.default_rng(0)
    assert [r for r, _ in knowledge.usable(config, rng, False)] == [swaps, walks]
    assert knowledge.places == [0, 1]  # swaps wins its cause, which stands where moves does
    knowledge.rules[moves] = Evidence(1, 3)  # below the threshold: the cause is swaps' own
    assert [r for r, _ in knowledge.usable(config, rng, False)] == [walks, swaps]
    assert knowledge.places == [1, 2]


def test_after_a_step_that_changed_nothing_rules_are_dropped_by_their_doubt():
    knowledge = Knowledge()
    sure = rule("right", {(-1, 0): "x", (0, 0): " "}, "x")
    unsure = rule("right", {(0, 0): "x", (1, 0): " "}, " ")
    knowledge.rules = {sure: Evidence(20, 0), unsure: Evidence(1, 0)}
    rng = np.random.default_rng(7)
    kept = {sure: 0, unsure: 0}
    trials = 2000
    for _ in range(trials):
        for r, _ in knowledge.usable(AgentConfig(), rng, nothing_happened=True):
            kept[r] += 1
    assert kept[sure] / trials == pytest.approx(Evidence(20, 0).expectation, abs=0.03)
    assert kept[unsure] / trials == pytest.approx(0.75, abs=0.03)
    for _ in range(50):
        assert len(knowledge.usable(AgentConfig(), rng, nothing_happened=False)) == 2


# --- prediction on hand-drawn maps ---------------------------------------------------------

GLYPHS = " xofzkvu"


def belief_of(text: str) -> Belief:
    """A belief holding the drawn map, as the observer would have written it."""
    rows = art(text)
    codebook = Codebook()
    for glyph in GLYPHS:
        codebook.code(glyph)
    belief = Belief((len(rows), len(rows[0])), codebook)
    for r, row in enumerate(rows):
        for c, glyph in enumerate(row):
            belief.grid[PAD + r, PAD + c] = codebook.code(glyph)
    return belief


def predictor_for(belief: Belief, rules: list[Rule], focus: str = "x",
                  **options) -> tuple[Predictor, Prediction]:
    codes = belief.codebook.codes
    focus_codes = [codes[g] for g in focus]
    predictor = Predictor([(r, 0.9) for r in rules], codes, belief.padded_width, focus_codes,
                          where=belief.flat, self_code=codes["x"], **options)
    inner = belief.inner
    anchors = tuple(belief.flat((int(r), int(c)))
                    for r, c in np.argwhere(np.isin(inner, focus_codes)))
    start = Prediction(belief.cells(), anchors, (), 1.0, 0.0, False)
    return predictor, start


def rows_of(belief: Belief, state: Prediction) -> list[str]:
    grid = np.frombuffer(state.cells, dtype=np.uint8).reshape(belief.grid.shape)
    glyphs = belief.codebook.glyphs
    return ["".join(glyphs[c] for c in row) for row in grid[PAD:-PAD, PAD:-PAD]]


def turned(*rules: Rule) -> list[Rule]:
    return [variant for r in rules for variant in all_turns(r)]


WALKING = turned(STEP_RIGHT, LEAVE_RIGHT)
WALLS = turned(rule("right", {(0, 0): "x", (1, 0): "o"}, "x"),
               rule("right", {(-1, 0): "x", (0, 0): "o"}, "o"))
EATING = turned(rule("right", {(-1, 0): "x", (0, 0): "f"}, "x", reward=1),
                rule("right", {(0, 0): "x", (1, 0): "f"}, " ", reward=1))


def fences(reward: int) -> list[Rule]:
    return turned(rule("right", {(-1, 0): "x", (0, 0): "z"}, "x", reward=reward),
                  rule("right", {(0, 0): "x", (1, 0): "z"}, " ", reward=reward))


def test_predicted_map_for_moving_right():
    belief = belief_of("""
        oooooo
        ox   o
        oooooo
        """)
    predictor, start = predictor_for(belief, WALKING + WALLS)
    state = predictor.predict(start.cells, start.anchors, (), "right")
    assert rows_of(belief, state) == art("""
        oooooo
        o x  o
        oooooo
        """)
    assert state.certainty == 1.0
    assert state.reward == 0 and not state.desired and not state.avoided
    assert state.anchors == (belief.flat((1, 2)),)  # the agent is followed to its new cell
    again = predictor.predict(state.cells, state.anchors, (), "right")
    assert rows_of(belief, again)[1] == "o  x o"
    # into the wall: nothing changes, so there is no prediction to plan with
    assert predictor.predict(start.cells, start.anchors, (), "left") is None
    assert predictor.predict(start.cells, start.anchors, (), "up") is None


STAYS_BEHIND = turned(rule("right", {(0, 0): "o", (1, 0): "x"}, "o"))
"""Learned once when walking away from a wall: the wall behind stays a wall."""


@pytest.mark.parametrize("extra", [[], STAYS_BEHIND], ids=["alone", "a wall known to stay behind"])
def test_prediction_is_unsure_when_the_cell_ahead_holds_an_unseen_glyph(extra):
    # a rule that the wall behind stays matches in full, but only says that its own cell keeps
    # what it holds: the unseen glyph ahead is still unsure, not a step that changes nothing
    belief = belief_of("""
        oooooo
        oxk  o
        oooooo
        """)
    predictor, start = predictor_for(belief, WALKING + WALLS + EATING + extra)
    state = predictor.predict(start.cells, start.anchors, (), "right")
    assert state is not None
    assert 0.0 < state.certainty < 1.0
    assert state.certainty == pytest.approx(0.5)  # one of each rule's two preconditions holds
    assert rows_of(belief, state)[1] == "o x  o"
    assert not state.desired and not state.avoided
    # a certain step elsewhere is still certain
    for blocked in ("up", "left"):
        assert predictor.predict(start.cells, start.anchors, (), blocked) is None


LEAVE_FROM_FLOOR = rule("right", {(-1, 0): " ", (0, 0): "x"}, " ")
"""Learned walking right with floor behind: the agent's cell becomes free. It holds in full
wherever the agent has floor behind, whatever lies ahead."""


def corridor(row: str) -> Belief:
    """A belief of one row between walls: ``row`` drawn between a wall above and below."""
    return belief_of(f"""
        oooooo
        {row}
        oooooo
        """)


def step_right(belief: Belief, **options) -> Optional[Prediction]:
    """The prediction of a step right by the rules for arriving on the floor and for leaving
    a cell with floor behind (which holds wherever the agent has floor behind it)."""
    predictor, start = predictor_for(belief, [STEP_RIGHT, LEAVE_FROM_FLOOR], **options)
    return predictor.predict(start.cells, start.anchors, (), "right")


def test_a_step_into_a_cell_not_seen_yet_is_unsure_even_where_leaving_is_certain():
    # the rule for leaving matches in full, the one for arriving only in part (the cell ahead
    # is unknown): without the agent persisting, the agent is foreseen nowhere, for certain,
    # and the way into what it has not seen is a dead end to the planner
    belief = corridor("o x..o")
    before = step_right(belief)
    assert before.certainty == 1.0 and "x" not in "".join(rows_of(belief, before))
    state = step_right(belief, agent_persists=True)
    assert state.certainty == pytest.approx(0.5)  # as sure as the rule that puts it ahead
    # where the agent has seen what lies ahead, the arriving rule failed on what it saw:
    # walking into the wall stays as the rules have it
    assert step_right(corridor("o xo.o"), agent_persists=True).certainty == 1.0


def test_a_step_into_something_never_walked_into_is_unsure_where_the_agent_would_vanish():
    # food the agent has seen but never walked into: the rule for arriving fails on it, as it
    # fails on a wall, but only the wall has been tried; a step into the food that foresees
    # the agent nowhere is then as unsure as a step into the unseen
    belief = corridor("o xfoo")
    codes = belief.codebook.codes
    tried = frozenset(codes[g] for g in " o")
    state = step_right(belief, agent_persists=True, walked_into=tried)
    assert state.certainty == pytest.approx(0.5)
    # not counted, the agent vanishes into the food for certain, and curiosity never goes
    for walked_into in (None, tried | {codes["f"]}):
        assert step_right(belief, agent_persists=True, walked_into=walked_into).certainty \
            == 1.0
    # the wall, walked into before, stays as the rules have it
    assert step_right(corridor("o xoof"), agent_persists=True, walked_into=tried).certainty \
        == 1.0


def test_a_step_that_would_put_the_agent_nowhere_known_leaves_it_where_it_was():
    # the rule for leaving holds in full beside the wall, the one for arriving fails on the
    # wall, walked into before: the step foresees the agent staying, as a step into a wall
    # does, not vanishing; so a slip that went as it can be told from a step that failed
    walled = corridor("o xoof")
    tried = frozenset(walled.codebook.codes[g] for g in " o")
    staying = dict(agent_persists=True, walked_into=tried, stays_unless_placed=True)
    assert step_right(walled, **staying) is None
    predictor, start = predictor_for(walled, [STEP_RIGHT, LEAVE_FROM_FLOOR], **staying)
    assert predictor.foresees_nothing(start.cells, start.anchors, (), "right")
    vanished = step_right(walled, agent_persists=True, walked_into=tried)
    assert rows_of(walled, vanished)[1] == "o  oof" and vanished.certainty == 1.0
    # where a rule would put the agent into a value never walked into, it stays unsure
    food = corridor("o xfoo")
    unsure = step_right(food, **staying)
    assert rows_of(food, unsure)[1] == "o  foo" and unsure.certainty == pytest.approx(0.5)
    # and a step that puts the agent somewhere is left as the rules have it
    walking = corridor("o x  o")
    assert rows_of(walking, step_right(walking, **staying))[1] == "o  x o"


def test_prediction_of_a_reward_and_of_a_loss():
    belief = belief_of("""
        oooooo
        oxf zo
        oooooo
        """)
    predictor, start = predictor_for(belief, WALKING + WALLS + EATING + fences(-1))
    eat = predictor.predict(start.cells, start.anchors, (), "right")
    assert rows_of(belief, eat)[1] == "o x zo"
    assert eat.certainty == 1.0 and eat.reward == 1
    assert eat.desired and not eat.avoided
    step = predictor.predict(eat.cells, eat.anchors, (), "right")
    assert rows_of(belief, step)[1] == "o  xzo" and step.reward == 0 and not step.desired
    burn = predictor.predict(step.cells, step.anchors, (), "right")
    assert rows_of(belief, burn)[1] == "o   xo"
    assert burn.certainty == 1.0 and burn.reward == -1
    assert burn.avoided and not burn.desired


def test_an_unsure_gain_is_not_desired_but_an_unsure_loss_is_avoided():
    belief = belief_of("""
        oooooo
        oxf  o
        oooooo
        """)
    # food rules that also want a key beyond the food: two of their three preconditions hold
    picky = [rule("right", {(-1, 0): "x", (0, 0): "f", (1, 0): "k"}, "x", reward=reward)
             for reward in (1, -1)]
    for r in picky:
        predictor, start = predictor_for(belief, WALKING + WALLS + [r])
        state = predictor.predict(start.cells, start.anchors, (), "right")
        assert state.certainty == pytest.approx(2 / 3)
        assert state.reward == r.reward
        assert not state.desired
        # a gain is only planned for once certain; a loss is kept away from while it is the
        # best guess, so an over-specific rule about a fence does not lure the agent onto
        # each fence in turn to find out whether this one hurts too
        assert state.avoided == (r.reward < 0)


# --- planning on hand-drawn maps -----------------------------------------------------------


def plan_for(text: str, rules: list[Rule], loss_steps: float = 0.0):
    belief = belief_of(text)
    predictor, start = predictor_for(belief, rules)
    found = search(predictor, start, MOVES4, lambda state: 0, horizon=100, queue_bound=2000,
                   max_states=20000, loss_steps=loss_steps)
    return belief, predictor, start, found


def replay(predictor: Predictor, start: Prediction, actions) -> list[Prediction]:
    states, state = [], start
    for action in actions:
        state = predictor.predict(state.cells, state.anchors, state.inventory, action)
        assert state is not None
        states.append(state)
    return states


def test_planner_finds_the_shortest_plan_to_food():
    belief, predictor, start, found = plan_for("""
        oooooo
        ox   o
        o    o
        o   fo
        oooooo
        """, WALKING + WALLS + EATING)
    assert found.achieve is not None
    actions = found.achieve.actions
    assert len(actions) == 5  # three right, two down: the Manhattan distance
    assert sorted(actions) == ["down", "down", "right", "right", "right"]
    states = replay(predictor, start, actions)
    assert all(s.certainty == 1.0 for s in states)
    assert [s.reward for s in states] == [0, 0, 0, 0, 1]
    final = rows_of(belief, states[-1])
    assert final[3][4] == "x" and "f" not in "".join(final)


def test_of_equally_short_plans_the_search_finds_the_one_that_keeps_its_way_first():
    """With an order of actions after each action that puts going on the same way first (as
    an agent that learned that turning costs timesteps has), the five-step plan to the food
    turns once, not four times."""
    text = """
        oooooo
        ox   o
        o    o
        o   fo
        oooooo
        """
    belief = belief_of(text)
    predictor, start = predictor_for(belief, WALKING + WALLS + EATING)
    straight_on = {before: tuple(sorted(MOVES4, key=lambda a: a != before))
                   for before in (None, *MOVES4)}
    found = search(predictor, start, MOVES4, lambda state: 0, horizon=100, queue_bound=2000,
                   max_states=20000, orders=straight_on, first="down")
    turns = sum(a != b for a, b in zip(found.achieve.actions, found.achieve.actions[1:]))
    assert len(found.achieve.actions) == 5 and turns == 1
    assert found.achieve.actions[0] == "down"  # and it starts the way it already went


def test_planner_goes_round_a_fence_that_costs_a_point():
    text = """
        ooooooo
        ox z fo
        o  z  o
        o     o
        ooooooo
        """
    belief, predictor, start, found = plan_for(text, WALKING + WALLS + EATING + fences(-1))
    assert found.achieve is not None
    actions = found.achieve.actions
    assert len(actions) == 8  # down 2, right 4, up 2 instead of right 4 through the fence
    states = replay(predictor, start, actions)
    assert all(s.reward >= 0 for s in states) and states[-1].reward == 1
    for state in states:
        rows = rows_of(belief, state)
        assert rows[1][3] == "z" and rows[2][3] == "z"  # the fence is never stepped on
    # a harmless fence is walked through: the detour is for the cost, not for the glyph
    _, _, _, through = plan_for(text, WALKING + WALLS + EATING + fences(0))
    assert len(through.achieve.actions) == 4


DETOUR = """
    ooooooo
    ox z fo
    o  z  o
    o  z  o
    o     o
    ooooooo
    """


FENCED = WALKING + WALLS + EATING + fences(-1)


def detour_plan(loss_steps: float):
    _, predictor, start, found = plan_for(DETOUR, FENCED, loss_steps)
    states = replay(predictor, start, found.achieve.actions)
    return found.achieve.actions, [state.reward for state in states]


def test_a_fence_is_crossed_only_when_the_steps_it_saves_are_worth_the_loss():
    # going round takes 10 steps; through the fence takes 4 and costs a point
    around, rewards = detour_plan(0.0)
    assert len(around) == 10 and rewards[-1] == 1 and min(rewards) == 0
    through, rewards = detour_plan(5.0)  # 4 steps and a point worth 5: 9 < 10
    assert through == ("right",) * 4 and rewards == [0, -1, 0, 1]
    around, rewards = detour_plan(6.0)  # 4 + 6 steps: no fewer than the detour
    assert len(around) == 10 and min(rewards) == 0
    around, rewards = detour_plan(6.5)  # 4 + 6.5 steps is more than the detour
    assert len(around) == 10 and min(rewards) == 0


def test_a_shortcut_may_lead_to_another_gain_when_that_costs_fewer_steps():
    # food two steps away behind a fence, and food five steps away without one
    text = """
        oooooooooo
        ofzx    fo
        oooooooooo
        """
    for loss_steps, plan in [(2.0, ("left", "left")), (3.0, ("right",) * 5)]:  # 4 < 5; 5 = 5
        _, _, _, found = plan_for(text, FENCED, loss_steps)
        assert found.achieve.actions == plan, loss_steps


def test_a_shortcut_is_only_made_of_certain_steps():
    passage = """
        oooooooo
        ox z{} fo
        o oooo o
        o      o
        oooooooo
        """
    for behind_the_fence, length in [("k", 9), (" ", 5)]:  # an unknown glyph, or free floor
        _, predictor, start, found = plan_for(passage.format(behind_the_fence), FENCED, 0.1)
        states = replay(predictor, start, found.achieve.actions)
        assert len(states) == length and all(state.certainty == 1.0 for state in states)
        assert min(state.reward for state in states) == (0 if length == 9 else -1)


def test_no_loss_is_paid_where_no_gain_can_be_had_without_one():
    """With food only behind the fence there is no way to shorten: a plan through it gains
    nothing net, and the agent does not pay for it."""
    _, _, _, found = plan_for("""
        ooooooo
        ox z fo
        ooooooo
        """, FENCED, 0.1)
    assert found.achieve is None


def test_planner_refuses_a_plan_through_the_only_way_if_it_costs():
    text = """
        ooooooo
        ox z fo
        ooooooo
        """
    belief, predictor, start, found = plan_for(text, WALKING + WALLS + EATING + fences(-1))
    assert found.achieve is None
    for plan in (found.curious, found.explore):
        if plan is not None:
            for state in replay(predictor, start, plan.actions):
                assert state.reward >= 0 and rows_of(belief, state)[1][3] == "z"
    _, _, _, through = plan_for(text, WALKING + WALLS + EATING + fences(0))
    assert through.achieve is not None and through.achieve.actions == ("right",) * 4


def test_planner_stops_at_uncertainty():
    """Only certain states are expanded: with an unknown glyph in the corridor, the plan that
    ends in front of it is the curious one, and nothing behind it is planned."""
    belief, predictor, start, found = plan_for("""
        ooooooo
        ox  kfo
        ooooooo
        """, WALKING + WALLS + EATING)
    assert found.achieve is None
    assert found.curious is not None
    assert found.curious.actions == ("right", "right", "right")
    assert found.curious.score == pytest.approx(0.5)


def test_a_half_matching_rule_elsewhere_leaves_a_certain_move_certain():
    """A rule about food that can never match in full (food against a wall) must not make
    every prediction unsure: up to ea644fb it did (certainty 0.5 for every move, the wall
    predicted to turn into food; fixed in 8b663eb), and the agent stayed CURIOUS (the room level of test_agent_learning,
    seed 9: 256 of 300 steps, score 3)."""
    belief = belief_of("""
        oooooo
        o x fo
        oooooo
        """)
    # an external hypothesis: food spreads to the free cell right of it, for a point; here the
    # cell right of the food is a wall, so it matches one precondition of two, and never more
    spreads = rule("left", {(-1, 0): "f", (0, 0): " "}, "f", reward=1)
    predictor, start = predictor_for(belief, WALKING + WALLS + [spreads], focus="xf")
    state = predictor.predict(start.cells, start.anchors, (), "left")
    assert state.certainty == 1.0  # the highest score in the state is 1.0: the agent's move
    assert rows_of(belief, state)[1] == "ox  fo"  # (applied in part, it turns the wall to food)


def test_a_rule_about_the_world_matched_in_part_brings_in_nothing_that_is_not_there():
    """A cat walking down beside the cup teaches a rule anchored on the cup too. Matched there
    in part, with no cat above, it foresaw a cat appearing out of the floor: such phantom cats
    were never seen nor refuted, and food-with-cat plans went round them for good (seed 7
    stopped at 17 points from step 200 on; 100 in 1,000 steps without the phantoms)."""
    walks_in = rule("right", {(0, -1): "v", (0, 0): " ", (1, 0): "u"}, "v")
    walks_off = rule("right", {(0, 0): "v", (0, 1): " "}, " ")

    def step_right(text: str) -> tuple[list[str], float]:
        belief = belief_of(text)
        predictor, start = predictor_for(belief, WALKING + WALLS + [walks_in, walks_off],
                                         focus="xuv", encounter_curiosity=True)
        state = predictor.predict(start.cells, start.anchors, (), "right")
        return rows_of(belief, state)[1:4], state.certainty

    assert step_right("""
        oooooo
        o    o
        o u  o
        ox   o
        oooooo
        """) == (["o    o", "o u  o", "o x  o"], 1.0)  # no cat above: none walks in
    assert step_right("""
        oooooo
        ov   o
        o u  o
        ox   o
        oooooo
        """) == (["o    o", "ovu  o", "o x  o"], 1.0)
    # nor does a cat come out of the agent, standing where the cat would come from: the rule
    # fails only where the agent stands, but that is no cat to walk in
    assert step_right("""
        oooooo
        ox   o
        o u  o
        o    o
        oooooo
        """) == (["o x  o", "o u  o", "o    o"], 1.0)


def test_of_two_rules_matching_as_well_the_one_failing_farther_away_wins():
    """The sokoban puzzle, seed 1: having crossed one fence, the agent stood on its cell
    below a second fence, with a wall beyond. 'Moving up into free floor below a wall' and
    'moving up onto a fence below a fence' each matched two of three; the older rule, the move,
    won the tie, so the second shock was not foreseen. Where a rule fails matters: the fence
    rule fails two cells away, the move rule right where the agent steps."""
    walk = [rule("up", {(0, 0): "x", (0, -1): " ", (0, -2): "o"}, " "),
            rule("up", {(0, 1): "x", (0, 0): " ", (0, -1): "o"}, "x")]
    shock = [rule("up", {(0, 0): "x", (0, -1): "z", (0, -2): "z"}, " ", reward=-1),
             rule("up", {(0, 1): "x", (0, 0): "z", (0, -1): "z"}, "x", reward=-1)]
    belief = belief_of("""
        ooo
        ooo
        ozo
        oxo
        ooo
        """)
    predictor, start = predictor_for(belief, walk + shock)  # the move rules are older
    state = predictor.predict(start.cells, start.anchors, (), "up")
    assert state.reward == -1 and state.avoided
    assert state.certainty == pytest.approx(2 / 3)


def test_an_action_done_facing_a_way_turns_with_the_rule():
    from nace_cli.agent.rules import direction_word, turned
    assert [direction_word(a) for a in ("left", "drop-up", "pickup", "stay", "x-sideways")] == \
        ["left", "up", None, None, None]
    assert turned("drop-right") == "drop-down" and turned("toggle-up") == "toggle-right"
    assert turned("stay") == "stay"
    put = rule("drop-left", {(0, 0): " ", (1, 0): "x"}, "k", inventory=(1,),
               inventory_after=(0,))
    assert [r.action for r in all_turns(put)] == ["drop-left", "drop-up", "drop-right",
                                                  "drop-down"]
    # dropped to the right of the agent: the agent stands left of the cell
    assert set(all_turns(put)[2].conditions) == {(0, 0, " "), (0, -1, "x")}
    assert put.on_axis()


def test_of_equally_short_plans_a_wary_search_keeps_away_from_what_a_slip_could_cost():
    """Two six-step ways to the food: along the fences at the bottom, or along the top. The
    plain search takes the first it finds, along the fences; a wary one (a world that slips)
    takes the one where no slip could walk the agent into a fence."""
    text = """
        ooooooo
        o    fo
        o     o
        ox    o
        o zzz o
        ooooooo
        """
    belief = belief_of(text)
    predictor, start = predictor_for(belief, FENCED)
    beside_fences = []
    for wary in (False, True):
        found = search(predictor, start, MOVES4, lambda state: 0, horizon=100,
                       queue_bound=2000, max_states=20000, wary=wary)
        assert len(found.achieve.actions) == 6
        states = replay(predictor, start, found.achieve.actions)
        assert states[-1].reward == 1 and min(s.reward for s in states) == 0
        beside_fences.append(sum(
            rows_of(belief, state)[4][col] == "z"
            for state in states[:-1] for col in range(7)
            if rows_of(belief, state)[3][col] == "x"))
    assert beside_fences[0] > 0 and beside_fences[1] == 0


@pytest.mark.parametrize("borrowed", [True, False])
def test_a_step_with_a_load_never_carried_is_foreseen_unsure_by_the_rules_of_another(borrowed):
    # the agent has only ever stepped right empty-handed; now it carries something (a key of
    # a colour never carried): with ``borrowed_loads`` the step is foreseen as it goes
    # empty-handed, as likely as not, so it is worth trying; without, nothing foresees it
    belief = corridor("o x  o")
    predictor, start = predictor_for(belief, [STEP_RIGHT, LEAVE_FROM_FLOOR],
                                     borrowed_loads=borrowed)
    carrying = predictor.predict(start.cells, start.anchors, (3,), "right")
    if not borrowed:
        assert carrying is None
        return
    assert carrying.certainty == pytest.approx(0.5)
    assert carrying.inventory == (3,)  # what another load's rules say of the values is not said
    assert rows_of(belief, carrying)[1] == "o  x o"
    empty_handed = predictor.predict(start.cells, start.anchors, (), "right")
    assert empty_handed.certainty == 1.0 and rows_of(belief, empty_handed)[1] == "o  x o"


OPEN_ROOM_WITH_NEWS = """
    oooooooooooooooooooo
    ox k               o
    o                  o
    o                  o
    o                  o
    o                  o
    oooooooooooooooooooo
    """
"""A wide room the agent can walk all over, and one glyph near it that it has never walked
into: the only experiment there is to make."""


def test_a_search_with_nothing_to_gain_stops_soon_after_it_finds_an_experiment():
    """``brief``: where no rule foresees a gain, the search stops at the states it is given
    once it has an experiment worth making; where a rule foresees one (food it could eat,
    though none is in view), it searches the whole room as before."""
    belief = belief_of(OPEN_ROOM_WITH_NEWS)
    for rules, can_gain in ((WALKING + WALLS, False), (WALKING + WALLS + EATING, True)):
        predictor, start = predictor_for(belief, rules)
        assert predictor.can_gain is can_gain

        def plan(brief):
            return search(predictor, start, MOVES4, lambda state: 0, horizon=100,
                          queue_bound=2000, max_states=20000, brief=brief)
        full, brief = plan(None), plan((30, 0.9, False))
        assert full.states == 18 * 5 - 1 and not full.cut  # every cell of the room
        assert full.curious is not None and full.curious.score < 0.9
        assert full.curious.actions == ("right", "right")  # into the glyph
        if can_gain:
            assert brief.states == full.states
        else:
            assert full.states > brief.states >= 30 and brief.cut
            assert brief.curious.actions == full.curious.actions


def test_a_search_with_nothing_to_gain_goes_on_until_it_finds_an_experiment():
    """Past ``brief``'s states with no experiment found, the search goes on (exploring must
    not be cut short), and stops once it finds one."""
    belief = belief_of("""
        oooooooooooooooooooo
        ox                 o
        o                  o
        o         k        o
        o                  o
        o                  o
        oooooooooooooooooooo
        """)
    predictor, start = predictor_for(belief, WALKING + WALLS)

    def plan(brief):
        return search(predictor, start, MOVES4, lambda state: 0, horizon=100,
                      queue_bound=2000, max_states=20000, brief=brief)
    full, brief = plan(None), plan((5, 0.9, False))
    assert full.states == 18 * 5 - 1 and full.curious.score < 0.9
    assert 5 < brief.states < full.states and brief.cut
    assert brief.curious.actions == full.curious.actions


CAT_WALKS_DOWN = [r for action in MOVES4 for r in (
    rule(action, {(0, -1): "v", (0, 0): " "}, "v"),
    rule(action, {(0, 0): "v", (0, 1): " "}, " "))]
"""A cat that walks down by itself, whatever the agent does, until something stops it."""


@pytest.mark.parametrize("food, near", [((3, 1), True), ((5, 18), False)])
def test_where_the_world_moves_a_search_that_could_gain_stops_at_the_end_of_a_depth(
        food, near):
    """``brief`` with ``moving``: where the rules foresee the world move by itself and a
    gain could be foreseen, the search stops once it has an experiment and its states, but
    only once it has gone through the depth it was searching then, so that a gain as near
    as the experiment is found even where the experiment came first (food two steps down,
    the glyph two steps right); one farther off is given up for the experiment. Without
    ``moving`` it searches on, as where the world stands still."""
    rows = art(OPEN_ROOM_WITH_NEWS)
    rows[1] = rows[1][:11] + "v" + rows[1][12:]
    r, c = food
    rows[r] = rows[r][:c] + "f" + rows[r][c + 1:]
    belief = belief_of("\n".join(rows))
    predictor, start = predictor_for(belief, WALKING + WALLS + EATING + CAT_WALKS_DOWN,
                                     focus="xv")
    assert predictor.can_gain and predictor.world_moves

    def plan(brief):
        return search(predictor, start, MOVES4, lambda state: 0, horizon=100,
                      queue_bound=2000, max_states=20000, brief=brief)
    full, still, moving = plan(None), plan((1, 0.9, False)), plan((1, 0.9, True))
    assert full.achieve is not None and full.curious.actions == ("right", "right")
    assert still.states == full.states and still.achieve.actions == full.achieve.actions
    if near:
        assert full.achieve.actions == ("down", "down")
        assert moving.achieve is not None and moving.achieve.actions == ("down", "down")
    else:
        assert len(full.achieve.actions) > 10
        assert moving.achieve is None and moving.cut and moving.states < full.states / 10
        assert moving.curious.actions == ("right", "right")


TWO_EXPERIMENTS = """
    oooooooooooooooooooo
    ox k               o
    o                  o
    o                  o
    ok                 o
    o                  o
    oooooooooooooooooooo
    """
"""Two glyphs the agent has never walked into, two steps to its right and three below it:
two experiments, equally unsure."""


@pytest.mark.parametrize("window, down_worth, chosen", [
    (None, 3.0, ("right", "right")),  # no sights
    (0, 3.0, ("right", "right")),  # the other experiment is a step too far
    (1, 3.0, ("down", "down", "down")),  # in reach, and worth three times as much
    (1, 1.5, ("right", "right")),  # in reach, but not worth twice as much
])
def test_of_experiments_equally_unsure_the_search_takes_the_one_worth_most(window, down_worth,
                                                                           chosen):
    """``sights``: of the curious plans as unsure as the first found and at most ``window``
    steps longer, the one worth the most (here: whatever ends going down), if worth more than
    twice the first, takes its place; without it, with the other too far, or worth too
    little more, the first found stays."""
    belief = belief_of(TWO_EXPERIMENTS)
    predictor, start = predictor_for(belief, WALKING + WALLS)
    asked = []

    def worth(state, final, actions):
        asked.append(actions)
        return down_worth if actions[-1] == "down" else 1.0
    found = search(predictor, start, MOVES4, lambda state: 0, horizon=100, queue_bound=2000,
                   max_states=20000,
                   sights=None if window is None else (window, 2.0, worth))
    assert found.curious.actions == chosen and found.curious.score < 0.9
    assert all(len(actions) <= 2 + (window or 0) for actions in asked)


@pytest.mark.parametrize("few", [0, 3, 10_000])
def test_weighing_finds_the_same_cells_whichever_way_a_rule_is_matched(few, monkeypatch):
    """A rule's matches are checked one by one where its rarest value stands, or over the
    whole map at once where its values are all common: on random maps and rules, both count
    what a plain cell-by-cell reading counts."""
    from nace_cli.agent.hypothesizer import IN_REACH, _Matcher
    from nace_cli.agent.observer import StepChanges

    monkeypatch.setattr(_Matcher, "FEW", few)
    rng = np.random.default_rng(5)
    glyphs = [" ", "#", "o", "@", "*"]
    codes = {g: i + 1 for i, g in enumerate(glyphs)}
    height, width = 6, 7
    for trial in range(60):
        before = np.zeros((height + 2 * PAD, width + 2 * PAD), dtype=np.uint8)
        weights = [0.5, 0.3, 0.12, 0.05, 0.03]
        before[PAD - 1:PAD + height + 1, PAD - 1:PAD + width + 1] = rng.choice(
            [1, 2, 3, 4, 5], size=(height + 2, width + 2), p=weights)
        after = before.copy()
        flips = rng.random(after.shape) < 0.2
        after[flips] = rng.choice([1, 2, 3, 4, 5], size=int(flips.sum()))
        attended = rng.random((height, width)) < 0.85
        changed = attended & (before[PAD:-PAD, PAD:-PAD] != after[PAD:-PAD, PAD:-PAD])
        mismatched = attended & (rng.random((height, width)) < 0.1)
        step = StepChanges("left", before, after, attended, changed, mismatched, (0,), (0,),
                           (0, 0))
        attention = changed | mismatched
        matcher = _Matcher(step, attention)
        for _ in range(20):
            count = int(rng.integers(1, 4))
            offsets = [IN_REACH[i] for i in rng.choice(len(IN_REACH), count, replace=False)]
            conditions = tuple(sorted((dr, dc, glyphs[int(rng.choice(5, p=weights))])
                                      for dr, dc in offsets))
            result = int(rng.integers(1, 6))
            where = (int(rng.integers(height)), int(rng.integers(width))) \
                if rng.random() < 0.2 else None
            values_wrong = bool(rng.random() < 0.2)
            rule = Rule("left", (0,), conditions, glyphs[result - 1], 0, (0,), where)
            wrongs = rights = matched = 0
            for r in range(height):
                for c in range(width):
                    if not attended[r, c] or (where is not None and (r, c) != where) or any(
                            before[PAD + r + dr, PAD + c + dc] != codes[g]
                            for dr, dc, g in conditions):
                        continue
                    matched += 1
                    if values_wrong or after[PAD + r, PAD + c] != result:
                        wrongs += 1
                    elif attention[r, c]:
                        rights += 1
            expected = (wrongs, rights) if matched else None
            assert matcher.count(rule, codes, result, values_wrong) == expected, (trial, rule)


class RuleByRule:
    """A group of rules as it is, but without its buckets: matched rule by rule."""

    def __init__(self, group) -> None:
        self.__dict__.update(group.__dict__)
        self.buckets = None


@pytest.mark.parametrize("target", ["food-with-cat", "soccer"])
def test_the_bucketed_match_chooses_as_rule_by_rule_does(target, monkeypatch):
    """The predictor matches a group's rules cell by cell, the best ranked first and each
    cell's choice looked up under the cells it reads (``AnchorGroup.buckets``); matching
    every rule as it comes, in the group's order, must give the same choices in the same
    order, in a run that learns, on the cells where the agent stands too."""
    from nace_cli.agent import predictor as predictor_module
    from nace_cli.runner import AgentRun
    from nace_cli.targets import new_agent, open_target

    score_around, choice = predictor_module._score_around, predictor_module._bucket_choice
    calls = {"compared": 0, "agent on the cell": 0}

    def compared(cells, q, group, *rest):
        chosen = score_around(cells, q, group, *rest)
        if group.buckets is not None:
            calls["compared"] += 1
            assert score_around(cells, q, RuleByRule(group), *rest) == chosen
        return chosen

    def counted(cells, q, bucket, agent, encounter_code, in_the_way, walked_into):
        if in_the_way and cells[q - bucket[0]] == encounter_code:  # the agent on the cell
            calls["agent on the cell"] += 1
        return choice(cells, q, bucket, agent, encounter_code, in_the_way, walked_into)

    monkeypatch.setattr(predictor_module, "_score_around", compared)
    monkeypatch.setattr(predictor_module, "_bucket_choice", counted)
    opened = open_target(target)
    stepper = AgentRun(opened.env, new_agent(opened, AgentConfig(), 1), 1)
    for _ in range(40):
        stepper.step()
    assert calls["compared"] > 100 and calls["agent on the cell"] > 10, calls


def test_the_bucketed_match_chooses_as_rule_by_rule_does_on_random_rules(monkeypatch):
    """The same comparison as above on made-up groups: random rules of one to four
    preconditions (some on their own cell, some tied to what it holds), random maps with the
    agent in them, every setting the matching reads, and a memo small enough to be cleared
    often. The order of the choices counts (it breaks ties between anchors), so a lost
    reordering of the cells fails here where a short run may not show it."""
    import random

    from nace_cli.agent import predictor as predictor_module

    monkeypatch.setattr(predictor_module, "MEMO_LIMIT", 7)
    glyphs = {"@": 1, "b": 2, "c": 3, "#": 4, " ": 5}
    width, height = 10, 10
    padded = width + 2 * PAD

    rng = random.Random(5)
    compared = agent_on_cell = reordered = 0
    for _ in range(20):
        rules = set()
        many = rng.randint(3, 40)
        while len(rules) < many:
            offsets = {(0, 0)} if rng.random() < 0.7 else set()
            size = rng.randint(1, 4)
            while len(offsets) < size:
                offsets.add((rng.randint(-2, 2), rng.randint(-2, 2)))
            conditions = tuple(sorted((dr, dc, rng.choice("@bc# ")) for dr, dc in offsets))
            rules.add(Rule(rng.choice(("left", "right")), (), conditions,
                           rng.choice("@bc# "), rng.choice((-1, 0, 0, 1)),
                           () if rng.random() < 0.8 else (1,)))
        weighed = [(rule, rng.random()) for rule in sorted(rules)]
        predictor = Predictor(
            weighed, glyphs, padded, [1, 2, 3], self_code=1,
            world_curiosity=rng.random() < 0.5, encounter_curiosity=rng.random() < 0.7,
            agent_persists=rng.random() < 0.7, encounters_in_the_way=rng.random() < 0.7,
            walked_into=frozenset(rng.sample(range(1, 6), rng.randint(0, 4)))
            if rng.random() < 0.7 else None)
        settings = (predictor.encounter_code, predictor.persistent_code,
                    predictor.in_the_way, predictor.walked_into)
        for _ in range(100):
            cells = bytearray([4] * (padded * (height + 2 * PAD)))
            alphabet = rng.choice(((0, 2, 3, 4, 5), (0, 4, 5), (2, 4), (2, 3, 5, 4, 4)))
            inside = [r * padded + c for r in range(PAD, PAD + height)
                      for c in range(PAD, PAD + width)]
            for cell in inside:
                cells[cell] = rng.choice(alphabet)
            cells[rng.choice(inside)] = 1
            cells = bytes(cells)
            anchors = [cell for cell in inside if cells[cell] in (1, 2, 3)]
            for by_code in predictor.groups.values():
                for code, group in by_code.items():
                    if group.buckets is None:
                        continue
                    for q in anchors:
                        if cells[q] != code:
                            continue
                        chosen = predictor_module._score_around(cells, q, group, *settings)
                        assert chosen == predictor_module._score_around(
                            cells, q, RuleByRule(group), *settings)
                        compared += 1
                        relatives = [relative for relative, _ in chosen[0]]
                        order = [bucket[1] for bucket in group.buckets
                                 if bucket[1] in relatives]
                        reordered += relatives != order
                        agent_on_cell += predictor.in_the_way and any(
                            cells[q + bucket[1]] == predictor.encounter_code
                            for bucket in group.buckets)
    assert compared > 50_000 and reordered > 100 and agent_on_cell > 1000, \
        (compared, reordered, agent_on_cell)


def _foreseen(prediction: Optional[Prediction]) -> Optional[tuple]:
    """All a prediction says, with the rule it applied at each cell and how well it matched."""
    if prediction is None:
        return None
    return (prediction.cells, prediction.anchors, prediction.inventory, prediction.certainty,
            prediction.reward, prediction.objective,
            {cell: (compiled.rule, share) for cell, (compiled, share) in
             (prediction.applied or {}).items()})


@pytest.mark.parametrize("target", ["keys-and-doors", "food-with-cat",
                                    "minigrid:MiniGrid-Unlock-v0",
                                    "minigrid:MiniGrid-KeyCorridorS3R1-v0"])
def test_a_predictor_that_takes_over_rules_predicts_as_one_made_afresh(target, monkeypatch):
    """A predictor takes over from the one before it the rules of each action and load that
    are as they were (``Predictor.partitions``), with their groups and what those have worked
    out, and of the loads made again, the buckets of rules that are as they were
    (``AnchorGroup.freeze``). Made afresh from the same rules, with nothing taken over and
    nothing compiled before, a predictor must foresee the same from every state the agent
    decides in and one step on, in a run that learns, where some loads or buckets are taken
    over and some made again."""
    from nace_cli.agent import agent as agent_module
    from nace_cli.runner import AgentRun
    from nace_cli.targets import new_agent, open_target

    afresh: dict[int, Optional[Predictor]] = {}  # by id: every predictor made is entered
    counts = {"taken over": 0, "made again": 0, "buckets taken over": 0, "states": 0}

    class Recorded(Predictor):
        def __init__(self, *args, previous=None, **kwargs):
            super().__init__(*args, previous=previous, **kwargs)
            afresh[id(self)] = None
            if previous is not None:
                afresh[id(self)] = Predictor(*args, **{**kwargs, "compiled_parts": None})
                for load, part in self.partitions.items():
                    taken = part is previous.partitions.get(load)
                    counts["taken over" if taken else "made again"] += 1
                    if not taken:
                        counts["buckets taken over"] += sum(
                            group.taken_over for group in part.groups.values())

    monkeypatch.setattr(agent_module, "Predictor", Recorded)
    opened = open_target(target)
    agent = new_agent(opened, AgentConfig(), 1)
    stepper = AgentRun(opened.env, agent, 1)
    actions = opened.env.spec.actions
    for _ in range(120):
        stepper.next_decision()
        predictor, start = agent.model()
        twin = afresh.get(id(predictor))
        if twin is not None:
            assert (twin.can_gain, twin.world_moves, twin.gain_possible(start.cells)) == \
                (predictor.can_gain, predictor.world_moves, predictor.gain_possible(start.cells))
            assert list(twin.groups) == list(predictor.groups)
            states = [start] + [
                following for following in (
                    predictor.predict(start.cells, start.anchors, start.inventory, action,
                                      keep=False) for action in actions)
                if following is not None]
            for state in states:
                for action in actions:
                    assert _foreseen(twin.predict(state.cells, state.anchors, state.inventory,
                                                  action, keep=False)) == \
                        _foreseen(predictor.predict(state.cells, state.anchors,
                                                    state.inventory, action, keep=False))
                counts["states"] += 1
        stepper.step()
    assert counts["taken over"] + counts["buckets taken over"] > 30 and \
        counts["made again"] > 30 and counts["states"] > 200, counts


def test_a_predictor_takes_over_no_rules_that_a_glyph_seen_since_lets_match():
    """Rules on a glyph the map has not shown yet cannot match, and are left out; once it
    has been seen, a predictor following one that left them out must not take that over."""
    belief = belief_of("""
        oooooo
        oxf  o
        oooooo
        """)
    codes = belief.codebook.codes
    rules = [(r, 0.9) for r in WALKING + WALLS + EATING]
    unseen = {glyph: code for glyph, code in codes.items() if glyph != "f"}
    made = dict(padded_width=belief.padded_width, focus_codes=[codes["x"]], where=belief.flat,
                self_code=codes["x"])
    before = Predictor(rules, unseen, **made)
    after = Predictor(rules, codes, **made, previous=before)
    start = Prediction(belief.cells(), (belief.flat((1, 1)),), (), 1.0, 0.0, False)
    blind = before.predict(start.cells, start.anchors, (), "right")
    assert blind is None or blind.reward == 0
    eaten = after.predict(start.cells, start.anchors, (), "right")
    assert eaten.desired and eaten.reward == 1


def test_the_collector_is_paused_while_the_agent_decides_and_learns():
    """Deciding and learning run without the cyclic garbage collector (it made a sixth of a
    Dynamic-Obstacles run), and leave it as they found it: on after a step where it was on,
    off where the caller had turned it off."""
    import gc

    from nace_cli.runner import AgentRun
    from nace_cli.targets import new_agent, open_target

    opened = open_target("food-with-cat")
    agent = new_agent(opened, AgentConfig(), 1)
    stepper = AgentRun(opened.env, agent, 1)
    seen = {"deciding": set(), "learning": set()}
    model, learn = agent.model, agent.hypothesizer.learn

    def modelled(*args):  # what a decision is made on, inside it
        seen["deciding"].add(gc.isenabled())
        return model(*args)

    def learned(*args):  # what a step is learned from, inside learning
        seen["learning"].add(gc.isenabled())
        return learn(*args)

    agent.model, agent.hypothesizer.learn = modelled, learned
    assert gc.isenabled()
    for _ in range(40):
        stepper.step()
        assert gc.isenabled()
    assert seen == {"deciding": {False}, "learning": {False}}
    gc.disable()
    try:
        stepper.step()
        assert not gc.isenabled()
    finally:
        gc.enable()


def _printed_where_strings_hash_otherwise(program: str, data: bytes) -> list[str]:
    """What ``program`` prints, given ``data`` on its standard input, in two processes whose
    strings hash otherwise than here and than each other."""
    import subprocess
    import sys

    return [subprocess.run([sys.executable, "-c", program], input=data, capture_output=True,
                           check=True, env={**os.environ, "PYTHONHASHSEED": seed}
                           ).stdout.decode() for seed in ("1", "2")]


def test_a_rule_keeps_its_hash_and_turns_in_one_process_only():
    """A rule works out its hash and its quarter turn once and keeps them; its hash is the
    one of its fields, as the dataclass's own was, so that sets of rules iterate as before.
    Pickled, it leaves them behind: unpickled where strings hash otherwise, it is found by an
    equal rule made there, and turns as that one does."""
    import dataclasses
    import pickle

    made = Rule("right", (), ((0, -1, "@"), (0, 0, " ")), "@", 0, ())
    assert hash(made) == hash(tuple(getattr(made, f.name) for f in dataclasses.fields(Rule)))
    assert made.rotated() is made.rotated() and made.rotated().action == "down"
    again = Rule("right", (), ((0, -1, "@"), (0, 0, " ")), "@", 0, ())
    assert again == made and hash(again) == hash(made) and again is not made
    there = (
        "import pickle, sys\n"
        "from nace_cli.agent.rules import Rule\n"
        "sent = pickle.loads(sys.stdin.buffer.read())\n"
        "fresh = Rule('right', (), ((0, -1, '@'), (0, 0, ' ')), '@', 0, ())\n"
        "print({sent: 1}.get(fresh), {fresh: 2}.get(sent),"
        " {sent.rotated(): 3}.get(fresh.rotated()))\n")
    for printed in _printed_where_strings_hash_otherwise(there, pickle.dumps(made)):
        assert printed.split() == ["1", "2", "3"]


def test_rules_of_one_cause_compete_in_usable_even_when_made_in_another_process():
    """Of rules with the same cause the one best supported is planned with. A rule keeps the
    key of its cause: one pickled here and unpickled in another process (where strings hash
    otherwise) competes with its rivals there."""
    import pickle

    strong = Rule("right", (), ((0, -1, "@"), (0, 0, " ")), "@", 0, ())
    strong.cause_key()
    there = (
        "import pickle, sys\n"
        "from nace_cli.agent.config import AgentConfig\n"
        "from nace_cli.agent.hypothesizer import Knowledge\n"
        "from nace_cli.agent.rules import Evidence, Rule\n"
        "weak = Rule('right', (), ((0, -1, '@'), (0, 0, ' ')), ' ', 0, ())\n"
        "knowledge = Knowledge()\n"
        "knowledge.rules[weak] = Evidence(2, 1)\n"
        "knowledge.rules[pickle.loads(sys.stdin.buffer.read())] = Evidence(6, 0)\n"
        "print([rule.result for rule, _ in knowledge.usable(AgentConfig(), None, False)])\n")
    for printed in _printed_where_strings_hash_otherwise(there, pickle.dumps(strong)):
        assert printed.strip() == "['@']"
    knowledge = Knowledge()
    knowledge.rules[Rule("right", (), ((0, -1, "@"), (0, 0, " ")), " ", 0, ())] = Evidence(2, 1)
    knowledge.rules[strong] = Evidence(6, 0)
    knowledge.rules[Rule("left", (), ((0, 1, "@"), (0, 0, " ")), " ", 0, ())] = Evidence(2, 1)
    assert [(rule.action, rule.result) for rule, _ in
            knowledge.usable(AgentConfig(), None, False)] == [("right", "@"), ("left", " ")]
