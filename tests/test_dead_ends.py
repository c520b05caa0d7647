"""Dead ends a curious agent walks into, and the mechanisms that keep it out of them
(docs/agent.md: "Cautious experiments", "What stands behind a blocker")."""

from __future__ import annotations

import pytest

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.caution import Caution, most_matched
from nace_cli.agent.config import AgentConfig
from nace_cli.agent.predictor import Prediction
from nace_cli.runner import AgentRun
from nace_cli.world.generate import generate
from nace_cli.world.level import parse_level
from nace_cli.world.simulator import GridWorld

MAP_A = """name: map-a
map:
oooooooooooooooo
ox             o
o              o
o           0  o
o              o
o H            o
oooooooooooooooo
"""


def scripted(level_text: str, actions: str, **settings) -> tuple[NaceAgent, AgentRun]:
    """A run on the level in which a person takes ``actions`` (l r u d) for the agent."""
    world = GridWorld(parse_level(level_text))
    agent = NaceAgent(world.spec, AgentConfig(**settings), seed=1)
    stepper = AgentRun(world, agent, seed=1)
    names = {"l": "left", "r": "right", "u": "up", "d": "down"}
    for key in actions:
        stepper.step(names[key])
    return agent, stepper


def score_of(level_text: str, steps: int = 300, seed: int = 1, **settings) -> int:
    """The score of a run of the agent on the level."""
    world = GridWorld(parse_level(level_text))
    agent = NaceAgent(world.spec, AgentConfig(**settings), seed=seed)
    stepper = AgentRun(world, agent, seed=seed)
    stepper.run(steps)
    return stepper.finish().score


def test_a_ball_pushed_against_a_wall_first_does_not_teach_that_balls_never_move():
    level = """map:
oooooooooooooo
o            o
o x0o        o
o         0  o
o            o
oooooooooooooo
"""
    # a step down and back teaches moving; then blocked by the ball with a wall behind it;
    # then beside the other ball, in the open
    for behind, unsure in ((True, True), (False, False)):
        agent, _ = scripted(level, "du" + "r" + "d" + "r" * 7, behind_blockers=behind)
        assert agent.belief.agent == (3, 9)
        push = agent.imagine("right")  # None: certain that nothing happens
        assert (push is not None and push.certainty < 1.0) is unsure, behind
        blocked = [rule for rule in agent.knowledge.rules
                   if rule.action == "right" and {g for _, _, g in rule.conditions} >= {"x", "0"}]
        assert any("o" in {g for _, _, g in rule.conditions} for rule in blocked) is behind


def test_what_stands_behind_counts_for_objects_never_seen_alone_but_not_the_same_again():
    level = """map:
oooooooooooooo
o            o
o x0o        o
o   0        o
o     oo     o
oooooooooooooo
"""
    # two balls in view from the first step, so neither is ever alone: blocked by the one
    # against the wall, then beside the other, in the open; then into a wall with a wall
    # behind it
    agent, _ = scripted(level, "du" + "r" + "d" + "r")
    assert agent.belief.agent == (3, 3)
    blocked = [rule for rule in agent.knowledge.rules
               if rule.action == "right" and {g for _, _, g in rule.conditions} >= {"x", "0"}]
    assert any("o" in {g for _, _, g in rule.conditions} for rule in blocked)
    push = agent.imagine("right")  # the ball in the open: what a push does is not known
    assert push is not None and push.certainty < 1.0
    agent, _ = scripted(level, "du" + "dd" + "rrr" + "r")  # into a wall with a wall behind
    assert agent.belief.agent == (4, 5)
    walled = [rule for rule in agent.knowledge.rules
              if rule.action == "right" and {g for _, _, g in rule.conditions} >= {"x", "o"}]
    assert walled and all(len(rule.conditions) == 2 for rule in walled)


def predicted(agent: NaceAgent, at: tuple[int, int], ball: tuple[int, int],
              walls: tuple[tuple[int, int], ...] = ()) -> Prediction:
    """The agent's present state with the agent and the ball moved to ``at`` and ``ball``,
    and walls added at ``walls``."""
    predictor, start = agent.model()
    codes, belief = agent.codebook.codes, agent.belief
    cells = bytearray(start.cells)
    for cell in start.anchors:
        if cells[cell] in (codes["x"], codes["0"]):
            cells[cell] = codes[" "]
    for wall in walls:
        cells[belief.flat(wall)] = codes["o"]
    cells[belief.flat(ball)], cells[belief.flat(at)] = codes["0"], codes["x"]
    anchors = tuple(a for a in start.anchors if start.cells[a] not in (codes["x"], codes["0"]))
    return Prediction(bytes(cells), anchors + (belief.flat(ball), belief.flat(at)),
                      start.inventory, 1.0, 0.0, False)


def test_caution_refuses_a_push_that_puts_a_ball_against_a_wall_and_allows_the_rest():
    level = """map:
oooooooooo
o        o
o  x0    o
o        o
o        o
oooooooooo
"""
    # a step each way teaches how the agent moves; one push in the open, pushing every way
    agent, _ = scripted(level, "dulrr")
    predictor, _ = agent.model()
    caution = agent.caution(predictor)
    assert isinstance(caution, Caution)

    def allowed(at, ball, action, walls=()):
        before = predicted(agent, at, ball, walls)
        after = predictor.predict(before.cells, before.anchors, before.inventory, action)
        assert after is not None and after.certainty == 1.0
        return caution.allows(before, after, action)

    assert allowed((3, 4), (3, 5), "right")      # into the open: it can be pushed back
    assert allowed((1, 3), (2, 3), "down")
    assert not allowed((3, 5), (2, 5), "up")     # against the top wall: nothing gets behind it
    assert not allowed((3, 3), (3, 2), "left")   # against the left wall
    assert allowed((1, 3), (1, 4), "right")      # along the wall it already rests on
    # a wall where the agent would stand to push it straight back: back round the corner
    assert allowed((1, 5), (2, 5), "down", walls=((4, 5),))
    assert not allowed((1, 5), (2, 5), "down", walls=((4, 5), (3, 4), (3, 6)))


def test_map_a_is_scored_on_once_a_curious_agent_no_longer_corners_the_ball():
    # The map A: within 30 steps the paper's agent pushes the ball against the right
    # wall, from where it can never reach the goal.
    for seed in (1, 2):
        world = GridWorld(parse_level(MAP_A))
        stepper = AgentRun(world, NaceAgent(world.spec, AgentConfig(), seed=seed), seed=seed)
        stepper.run(300)
        assert stepper.finish().score >= 5
    # without caution, seed 2 corners the ball (seed 1 happens not to, with shared turns)
    world = GridWorld(parse_level(MAP_A))
    careless = NaceAgent(world.spec, AgentConfig(cautious_experiments=False), seed=2)
    stepper = AgentRun(world, careless, seed=2)
    stepper.run(300)
    assert stepper.finish().score == 0


def test_a_cup_swapped_with_the_agent_can_be_swapped_back():
    level = """map:
oooooooooo
o        o
o  xu    o
o        o
o        o
oooooooooo
"""
    agent, _ = scripted(level, "dulrr")  # the last step swaps agent and cup
    assert agent.belief.rows()[2][3:5] == "ux"
    predictor, start = agent.model()
    caution = agent.caution(predictor)
    after = predictor.predict(start.cells, start.anchors, start.inventory, "left")
    assert after is not None and after.certainty == 1.0
    assert agent.belief.rows(after.cells)[2][3:5] == "xu"
    assert caution.allows(start, after, "left")


def test_caution_keeps_one_ball_of_several_off_a_wall():
    """Balls that were never alone in view are no focus values, and caution used to take
    only focus values for objects: any value the agent's rules move one cell is one."""
    level = """map:
oooooooo
o      o
o  x0  o
o      o
o   0  o
oooooooo
"""
    agent, _ = scripted(level, "dulrr")  # the last step pushes a ball in the open
    assert "0" not in agent.focus.members  # two balls in view from the start
    assert agent.belief.rows()[2] == "o   x0 o"
    predictor, start = agent.model()
    caution = agent.caution(predictor)
    against_wall = predictor.predict(start.cells, start.anchors, start.inventory, "right")
    assert against_wall is not None and against_wall.certainty == 1.0
    assert agent.belief.rows(against_wall.cells)[2] == "o    x0o"
    assert not caution.allows(start, against_wall, "right")
    down = predictor.predict(start.cells, start.anchors, start.inventory, "down")
    assert down is not None and caution.allows(start, down, "down")  # moves no ball


SOKOBAN_ROOM = """name: two boxes by walls
episode-length: 300
ends-when-gone: box
map:
oooooooooooo
o     ooo  o
o       x  o
o=#        o
o      #= oo
o          o
oooooooooooo
"""


def test_the_first_push_of_a_box_is_not_toward_a_wall_while_other_experiments_are_left():
    """Before it has pushed anything, the agent's rules cannot say whether a push can be
    undone. Pushed down into the bottom row (the wall below not yet seen), the box beside
    its target can never be pushed up onto it; a wary agent tries that experiment last."""
    assert score_of(SOKOBAN_ROOM, wary_experiments=True) >= 20
    assert score_of(SOKOBAN_ROOM, wary_experiments=False) <= 1


def test_an_untried_push_is_risky_toward_a_wall_but_not_toward_another_ball_or_the_edge():
    level = """map:
oooooooo
o      o
o  x   o
o 0 0 0o
o      o
oooooooo
"""
    agent, _ = scripted(level, "lr")  # it has moved, but never touched a ball
    predictor, _ = agent.model()
    caution = agent.caution(predictor)

    def risky(at, action, ball=(3, 2)):
        return caution.contact(predicted(agent, at, ball), action)[1]

    assert risky((2, 2), "down")          # into the bottom row, a wall past it
    assert risky((3, 3), "left")          # the ball beside the left wall: pushed into it
    assert not risky((1, 2), "down", (2, 2))  # floor past it: it can be pushed back
    assert not risky((3, 3), "right", (3, 4))  # another ball past it, which would move too
    assert risky((3, 5), "right", (3, 6))  # beyond it a cell not seen yet, inside the map
    # walls are never seen to change, but the map's edge has nothing beyond them
    assert not risky((1, 4), "up", (3, 2))
    # the first push: balls are known to move now, so a contact is no first one (and with
    # ``wary_pushes`` off, no experiment at all)
    pushed, _ = scripted(level, "ldd", wary_pushes=False)
    caution = pushed.caution(pushed.model()[0])
    assert caution.contact(predicted(pushed, (2, 2), (3, 2)), "down") == \
        (pushed.belief.flat((3, 2)), False)


SOKOBAN_SECOND_BOX = """name: the second box beside the bottom row
episode-length: 300
ends-when-gone: box
map:
oooooooooooo
o      o   o
o      #=  o
o  oo      o
o xo   # = o
o          o
oooooooooooo
"""


def test_a_box_seen_to_change_is_not_first_pushed_a_new_way_into_a_dead_end():
    """The first box the agent walks into goes onto its target: the box has changed, so no
    contact with a box is a first contact any more, yet no push of one has been seen. Pushing
    the second down into the bottom row loses it; a wary agent pushes it another way first,
    and learns that boxes move before it ever needs to push one down."""
    assert score_of(SOKOBAN_SECOND_BOX, wary_pushes=True) >= 20
    assert score_of(SOKOBAN_SECOND_BOX, wary_pushes=False) <= 1


def test_an_unsure_push_of_what_has_changed_is_an_experiment_on_its_kind():
    level = """map:
oooooooooo
o        o
o x   0  o
o        o
o     0  o
o        o
oooooooooo
"""
    # walk right into the upper ball: it moves on, so balls are seen to change
    agent, _ = scripted(level, "rrrr")
    predictor, _ = agent.model()
    caution = agent.caution(predictor)
    ball = agent.codebook.codes["0"]

    def contact(at, action, balls):
        return caution.contact(predicted(agent, at, *balls), action)


    # the lower ball pushed down lands in the bottom row: nothing can push it back up
    assert contact((3, 6), "down", [(4, 6)]) == ((ball, "down"), True)
    # pushed up from below it lands with floor past it: it could be pushed back
    assert contact((5, 6), "up", [(4, 6)]) == ((ball, "up"), False)
    # a wall is never seen to change: walking into it is no experiment on a kind
    assert contact((1, 1), "up", [(4, 6)]) == (agent.belief.flat((0, 1)), False)
    agent, _ = scripted(level, "rrrr", wary_pushes=False)
    caution = agent.caution(agent.model()[0])
    assert contact((3, 6), "down", [(4, 6)]) == (agent.belief.flat((4, 6)), False)


def test_a_box_stopped_by_a_box_behind_it_is_learned_with_that_box_but_a_wall_behind_a_wall_not():
    level = """map:
oooooooooooo
o          o
o x##   oo o
o          o
oooooooooooo
"""
    def right_rules(agent):
        return [rule for rule in agent.knowledge.rules if rule.action == "right"]

    for kin in (True, False):
        # a step down and back teaches moving; then right into the box with a box behind it
        agent, _ = scripted(level, "du" + "r", kin_behind_blockers=kin)
        assert agent.belief.agent == (2, 2)  # it did not move: the second box held the first
        boxes = [sum(glyph == "#" for _, _, glyph in rule.conditions)
                 for rule in right_rules(agent) if ("x" in {g for _, _, g in rule.conditions})]
        assert (max(boxes) == 2) is kin, (kin, right_rules(agent))
    # walls are what the map is made of most: one behind another is nothing new
    agent, _ = scripted(level, "du" + "d" + "rrrrr" + "u" + "r")
    assert agent.belief.agent == (2, 7)
    walls = [sum(glyph == "o" for _, _, glyph in rule.conditions)
             for rule in right_rules(agent) if rule.conditions and
             any(glyph == "o" and (dr, dc) == (0, 1) for dr, dc, glyph in rule.conditions)]
    assert walls and max(walls) == 1


def test_a_rule_left_out_at_random_is_not_overruled_by_a_correction_that_says_less():
    """After a step that changes nothing, rules are left out of the next prediction at random.
    Where the rule left out was the one that knew a box with a box behind it stays, the next
    blocked push was foreseen by the move rule, wrongly, and its correction said "a box ahead:
    the agent stays", which every box then matches in full. A rule that says more and was
    only left out now keeps that correction from being made."""
    level = """map:
oooooooooooo
o          o
o x##      o
o          o
oooooooooooo
"""
    def says_less(seed: int, known: bool) -> bool:
        world = GridWorld(parse_level(level))
        agent = NaceAgent(world.spec, AgentConfig(known_say_more=known), seed=seed)
        stepper = AgentRun(world, agent, seed=seed)
        for action in ("down", "up", "right", "right", "right", "right"):
            stepper.step(action)
        return any(rule.action == "right" and rule.result == "x" and
                   sorted(rule.conditions) == [(0, 0, "x"), (0, 1, "#")]
                   for rule in agent.knowledge.rules)
    seeds = range(1, 25)
    assert any(says_less(seed, known=False) for seed in seeds)
    assert not any(says_less(seed, known=True) for seed in seeds)


def test_a_box_is_not_placed_on_the_one_target_another_box_can_still_reach():
    """``nace generate sokoban --width 24 --height 12 --seed 6``: a box stands against the
    right wall, where it can only be pushed up and down, and the one target in its column is
    also the nearest target of another box. Placed there first, that box leaves the one by
    the wall with no target for good, and the room is never cleared for a new layout; with
    ``spare_other_gains`` the agent places another box first."""
    level = generate("sokoban", 24, 12, 6)
    spared = score_of(level)
    greedy = score_of(level, spare_other_gains=False)
    assert greedy <= 5  # five boxes of six, the sixth stranded
    assert spared >= 10  # the room cleared, and the next one begun


def test_a_gain_that_strands_waits_for_a_deeper_search_that_finds_one_that_does_not():
    """The same map, agent seed 2: the only gain the search finds places a box on the target
    the box by the wall needs (step 87). A search with eight times the budget
    (``deep_past_strands``) finds a gain that strands nothing, and the room is cleared by
    step 162. Without it, the fifth box is placed on that target at step 123, and the run
    stays at 5."""
    level = generate("sokoban", 24, 12, 6)
    assert score_of(level, steps=180, seed=2) >= 7
    assert score_of(level, steps=180, seed=2, deep_past_strands=False) <= 5


CUP_ROOM = """name: cup-room
objective: cup above table
map:
oooooooo
oxu    o
o      o
o  T   o
oooooooo
"""


def swaps_that_empty(agent: NaceAgent) -> list:
    """The agent's rules that foresee its cell left empty as it moves into the cup."""
    return [rule for rule in agent.knowledge.rules
            if rule.result == " " and {"x", "u"} <= {glyph for _, _, glyph in rule.conditions}]


@pytest.mark.parametrize("brief", [True, False])
def test_a_cup_the_level_takes_away_once_on_the_table_does_not_teach_that_swaps_destroy_it(
        brief):
    """Four swaps teach the agent how the cup moves; the fifth puts it above the table, as
    foreseen, and the level makes it reappear elsewhere at once. Learned from as seen, that
    step says a swap leaves the agent's cell empty; with ``brief_objectives`` it is learned
    from as foreseen at the objective's cells."""
    agent, stepper = scripted(CUP_ROOM, "rlrldrurdl", brief_objectives=brief)
    assert stepper.finish().objectives == 1
    assert agent.last_decision.expected.objective  # the agent foresaw the placement
    assert (swaps_that_empty(agent) == []) is brief


SHARED_ROOM = """name: one target for two boxes
map:
oooooooooooo
o          o
o          o
o          o
o x # =    o
o          o
oooooooooooo
"""

SHARED_LAYOUT = [  # box A in the top row, B below the targets, C against the right wall
    "oooooooooooo",
    "o==    #  =o",
    "o #       #o",
    "o x        o",
    "o          o",
    "o          o",
    "oooooooooooo",
]


def laid_out(agent: NaceAgent, rows: list[str]) -> Prediction:
    """A state of the agent's map with ``rows`` written over it (glyphs it has seen)."""
    predictor, start = agent.model()
    codes, belief = agent.codebook.codes, agent.belief
    cells = bytearray(start.cells)
    for r, row in enumerate(rows):
        for c, glyph in enumerate(row):
            cells[belief.flat((r, c))] = codes[glyph]
    anchors = tuple(i for i, code in enumerate(cells) if code in predictor.focus_codes)
    return Prediction(bytes(cells), anchors, start.inventory, 1.0, 0.0, False)


def test_most_matched_gives_each_object_a_cell_of_its_own():
    assert most_matched([]) == 0
    assert most_matched([frozenset({1}), frozenset({1})]) == 1
    assert most_matched([frozenset({1, 2}), frozenset({1})]) == 2  # the first moves over
    assert most_matched([frozenset(), frozenset({3}), frozenset({3, 4}), frozenset({4})]) == 2


@pytest.mark.parametrize("shared", [True, False])
def test_a_box_placed_where_two_others_are_left_one_target_between_them_strands(shared):
    """Box B pushed up onto the near target leaves box A, in the top row, only the far
    target, which box C against the right wall can reach too: each still has a gain in reach,
    but only one of them can be placed. With ``shared_targets`` that gain strands; without,
    only a box left with no gain at all does."""
    agent, stepper = scripted(SHARED_ROOM, "dulrrrr", shared_targets=shared)
    assert stepper.score == 1  # the box pushed once in the open, then onto its target
    predictor, _ = agent.model()
    caution = agent.caution(predictor)
    assert isinstance(caution, Caution)
    before = laid_out(agent, SHARED_LAYOUT)
    up = predictor.predict(before.cells, before.anchors, before.inventory, "up")
    assert up is not None and up.desired
    assert agent.belief.rows(up.cells)[1][:3] == "o=*"
    assert caution.strands(before, up) is shared
    # pushed left first, B can go onto the far-left target: that strands nothing
    aside = laid_out(agent, [SHARED_LAYOUT[0], SHARED_LAYOUT[1], "o#        #o",
                             "ox         o", *SHARED_LAYOUT[4:]])
    into_corner = predictor.predict(aside.cells, aside.anchors, aside.inventory, "up")
    assert into_corner is not None and into_corner.desired
    assert not caution.strands(aside, into_corner)
