"""The NACE agent: observe, learn, plan, act, through the environment interface only."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, replace
from typing import Callable, Optional

import numpy as np

from nace_cli.agent.caution import Caution, Verdicts
from nace_cli.agent.collection import paused_collection
from nace_cli.agent.config import AgentConfig
from nace_cli.agent.hypothesizer import DIRECTION, Focus, Hypothesizer, Knowledge, StepLearning
from nace_cli.agent.observer import StepChanges, observe
from nace_cli.agent.planner import Plan, SearchResult, search
from nace_cli.agent.predictor import Prediction, Predictor, signature
from nace_cli.agent.rules import Rule, direction_word, faces_a_way
from nace_cli.agent.state import (PAD, UNKNOWN, Belief, Codebook, Constants,
                                  FirstSight)
from nace_cli.world.env import EnvSpec, Observation

COMPILED_LIMIT = 50_000
"""Most rules whose compiled form is kept for the next predictor; past it, they start over."""

BEHAVIOURS = ("ACHIEVE", "CURIOUS", "EXPLORE", "BABBLE")
MANUAL = "MANUAL"
"""The behaviour of a step whose action a person chose."""


@dataclass
class Decision:
    """What the agent chose to do this step, and why."""

    action: str
    behaviour: str
    plan: tuple[str, ...]
    expected: Optional[Prediction]
    """The predicted state after ``action``."""
    final: Optional[Prediction]
    """The predicted state at the end of the plan."""
    certainty: float
    states: int


class NaceAgent:
    """Learns a grid world from scratch; ``seed`` fixes its own random choices."""

    def __init__(self, spec: EnvSpec, config: AgentConfig = AgentConfig(), seed: int = 0,
                 knowledge: Optional[Knowledge] = None, focus: Optional[Focus] = None) -> None:
        self.spec = spec
        self.config = config
        self.rng = np.random.default_rng([seed, 1])  # its own stream, apart from the world's
        self.codebook = Codebook()
        self.belief = Belief(spec.map_shape, self.codebook)
        self._first_sight = FirstSight(self.belief)
        """The layout the episode began with, as far as it was seen (``recall_layouts``)."""
        self._constants = Constants(self.belief)
        """What every episode began with, cell by cell (``recall_constants``)."""
        self._episode_began: Optional[int] = None  # the belief's time the episode began at
        inside = np.zeros_like(self.belief.grid)
        inside[PAD:PAD + self.belief.height, PAD:PAD + self.belief.width] = 1
        self._inside = inside.tobytes()
        """Which flat cells of the padded map lie inside it."""
        self.knowledge = knowledge if knowledge is not None else Knowledge()
        self.focus = focus if focus is not None else Focus()
        rotations = spec.symmetric if config.rotations is None else config.rotations
        independence = (spec.action_independent if config.action_independence is None
                        else config.action_independence)
        self.hypothesizer = Hypothesizer(config, spec.actions, rotations, independence)
        self.last_step: Optional[StepChanges] = None
        self.slipped: Optional[str] = None
        """With ``explain_slips``: the action the last step went as, where it went as another
        action's prediction said and not as the chosen one's (a slip); else None."""
        self.last_decision: Optional[Decision] = None
        self._applied: Optional[dict[tuple[int, int], Rule]] = None
        self._unsure: list[tuple[int, int]] = []
        self._costs: dict[tuple[Optional[str], str], tuple[int, int]] = {}
        """Timesteps spent and times taken, per (action before, action)."""
        self._worth: Optional[Callable[[Prediction, Prediction, tuple[str, ...]],
                                       Optional[float]]] = None
        """With ``curious_sights``: what a curious plan is worth, for this decision's searches."""
        self._sights: dict[str, list] = {}
        """With ``curious_sights``, per action and for each cell around the agent after it:
        how often the cell lay on the map, and how often it was in view (arrays twice the
        map's size, the agent at their centre)."""
        self._views: dict[str, tuple[np.ndarray, int]] = {}
        """With ``curious_sights``, per action: the cells around the agent in view more than
        half of the times they lay on the map after it (the action's view), and how many."""
        self._view_pairs: dict[frozenset, bool] = {}
        """Whether two actions' views share less than half of the cells either has."""
        self._views_differ = False
        """Whether the view depends on the action: two actions' views share less than half
        of the cells either has (MiniGrid's view lies ahead of the agent, so going left and
        going right show different cells; a level's lies all round it, the same for all)."""
        self._previous: Optional[str] = None
        """The action taken last in this episode."""
        self._checked = self._slips = 0
        """Steps whose outcome was compared with the other actions' predictions, and those of
        them that went as another action would have made them go: the slips seen."""
        self._vouched: set[Rule] = set()
        """With ``vouched_moves``: rules made or confirmed on a step that moved the agent the
        way its action is named after, which no slip can have brought about."""
        self._foreseen: list[tuple[int, int]] = []
        self._expected_grid: Optional[np.ndarray] = None
        self._observed = 0
        """Observations taken in so far; a model built after the last one still holds."""
        self._model: Optional[tuple[int, Predictor, Prediction]] = None
        self._predictor: Optional[Predictor] = None
        """The last predictor made: used again while the rules stay as they are."""
        self._deep_failed: Optional[tuple] = None
        """With ``deep_searches``: the rules and step of the last deeper search that found
        nothing."""
        self._planned_with: Optional[tuple] = None
        """The signature of the predictor the last search was made with."""
        self._searched_out = False
        """Whether the last search went through every state it could reach (it was not cut
        short) and found nothing worth following: ``brief_exploring``'s premise."""
        self._reached: Optional[frozenset[int]] = None
        """The cells (padded, flat) where the agent stood in the states of the last search
        that went through every state it could reach: while nothing changes, no state
        reached from here puts the agent anywhere else."""
        self._steps = 0
        self._gained = 0
        """Steps taken and net reward gained in them, over every episode of this agent."""
        self._last_gain = -1
        """The time of the last gain: the cells not seen since may hold what it used up."""
        self._stand_on: set[int] = set()
        """Values of cells the agent has stepped onto (free floor, food, a key, ...)."""
        self._moves: dict[str, Counter] = {}
        """How far each action has moved the agent, and how often."""
        self._all_moves: dict[str, Counter] = {}
        """The same, slips included, and steps that did not move it (``slips_by_moves``)."""
        self._walked_into: set[int] = set()
        """Values of cells the agent has moved toward, whatever came of it."""
        self._met: set[int] = set()
        """Values the agent has walked into, or seen change whatever changed them (a ball it
        pushed, a cat): a first contact with them is news no more (``wary_experiments``)."""
        self._changing: set[int] = set()
        """Values seen to change, whatever changed them (a box pushed, a ball rolling): an
        unsure step into one is an experiment on what the step does to its kind, and may
        lose it for good (``wary_pushes``)."""
        self._compiled: tuple[tuple, dict] = ((), {})
        """What the predictors worked out for each rule, and the agent's code and the map's
        width it holds for (``Predictor.compiled_parts``)."""
        self._verdicts: Optional[tuple[Predictor, tuple, Verdicts]] = None
        """The predictor and basis of the last caution, with its verdicts, to share with the
        next caution of the same (:meth:`caution`)."""
        self._left_behind: Counter = Counter()
        """Values the agent has left behind where it stood: the most common is the floor."""
        self._overdue: Optional[int] = None
        """While the agent goes for a gain: the step by which the first plan of the run of
        plans promised it. Past it, the plans evidently rest on something wrong."""

    # --- observing and learning -----------------------------------------------------------
    def start(self, observation: Observation) -> None:
        """The first observation of an episode: the map starts empty, the rules stay. With
        ``recall_layouts``, an episode that begins as the last one did (the agent in the same
        place, seeing the same) starts from the map as the last episode first saw it."""
        begun = (observation.origin, observation.window, observation.agent,
                 tuple(observation.values))
        if self.config.recall_constants and self._episode_began is not None:
            self._constants.fold(self._first_sight, self._episode_began)
        self._episode_began = self.belief.time + 1
        same = self._first_sight.begin(begun)
        self.belief.forget()
        if same and self.config.recall_layouts:
            self._first_sight.recall(self.belief)
        if self.config.recall_constants:
            self._constants.recall(self.belief)
        self.last_decision = None  # a plan of the last episode means nothing in this one
        self._previous = None
        self._overdue = None
        self._expected_grid, self._applied, self._unsure, self._foreseen = None, None, [], []
        self.last_step = observe(self.belief, observation, None, None,
                                 self.config.state_tracking)
        self._observed += 1
        self._first_sight.note(self.belief)
        self._track_focus(self.last_step)

    def learn(self, observation: Observation) -> StepChanges:
        """Take in the observation that followed the last decision, and learn from it."""
        with paused_collection():
            return self._learn(observation)

    def _learn(self, observation: Observation) -> StepChanges:
        action = self.last_decision.action if self.last_decision else None
        was_at = self.belief.agent
        entered = int(self.belief.grid.flat[self.belief.flat(observation.agent)])
        way = DIRECTION.get(action)
        toward = None if way is None else \
            int(self.belief.grid.flat[self.belief.flat((was_at[0] + way[0], was_at[1] + way[1]))])
        decided_with = self._model if self._model is not None and \
            self._model[0] == self._observed else None
        step = observe(self.belief, observation, action, self._expected_grid,
                       self.config.state_tracking, self._unsure, self._foreseen)
        self._observed += 1
        self._first_sight.note(self.belief)
        shift = (observation.agent[0] - was_at[0], observation.agent[1] - was_at[1])
        if action is not None:
            self._all_moves.setdefault(action, Counter())[shift] += 1
        self.slipped = None
        expected = self.last_decision.expected if self.last_decision else None
        if self.config.explain_slips and decided_with is not None and expected is not None:
            self.slipped = self._other_action_seen(step, expected, decided_with[1],
                                                   decided_with[2], shift)
            self._checked += 1
            self._slips += self.slipped is not None
        off_line = False
        if self.slipped is None and action is not None and self.config.explain_slips:
            # slips known by the agent's move alone, where no prediction told them
            if self.config.off_line_slips:
                self.slipped = self._moved_off_line(action, shift)
                off_line = self.slipped is not None
            if self.slipped is None and way is None and expected is None and \
                    self.config.slips_by_moves and self.config.wayless_slips:
                # no rule foresaw what an action named after no way would do: whether it
                # went as a move is a matter of how it has moved the agent before
                self.slipped = self._moved_as_another(action, shift)
            if self.slipped is not None:
                self._checked += decided_with is None or expected is None
                self._slips += 1
        # a slip: the step went as another action would have made it go, not as the chosen
        # one; it says nothing of what the chosen action does, so nothing is learned of it
        # nor from a step the time ran out on: the world may have cut the action short (a
        # MiniGrid move that turned with the last timestep and never stepped forward); nor
        # from a step the environment says it did only part of (a move that only turned)
        cut_short = (self.config.skip_cut_short and observation.timed_out) or \
            (self.config.skip_unfinished and observation.unfinished)
        learning = action is not None and self.slipped is None and not cut_short
        lesson = (step, self._applied) if learning else None
        if learning and self.config.brief_objectives and expected is not None and \
                expected.objective:
            lesson = (self._as_objective_made(step, expected), self._applied)
        if self.slipped is not None and self.config.slips_as_done and not cut_short and (
                off_line or step.values_before != step.values_after):
            # ... but a slip that gained or lost is a step of the action it went as, and
            # is learned from as one: a gain may be rare (a catch); so is a move that went
            # the way another move is named after, which is that move for certain
            predictor, start = decided_with[1:] if decided_with is not None else (None, None)
            lesson = self._as_done(step, self.slipped, predictor, start)
        if observation.agent != was_at:
            if learning and abs(shift[0]) + abs(shift[1]) == 1:
                self._moves.setdefault(action, Counter())[shift] += 1
            if entered:
                self._stand_on.add(entered)
            left = int(self.belief.grid.flat[self.belief.flat(was_at)])
            if left:
                self._left_behind[left] += 1
        if learning and toward is not None:
            self._met.add(toward)
            self._walked_into.add(toward)
        if learning:
            spent, times = self._costs.get((self._previous, action), (0, 0))
            self._costs[(self._previous, action)] = (spent + observation.timesteps, times + 1)
            if self.config.curious_sights:
                self._note_sight(action)
        if action is not None:
            self._previous = action
        self._track_gains(observation)
        self._track_focus(step)
        if lesson is not None:
            learned, applied = lesson
            self.hypothesizer.rivals_count = self.config.rival_evidence and self._slips > 0
            # a loss foreseen for certain (a gain foreseen is sought again, and what else was
            # taken for its cause is tested then; a loss foreseen is never tried again)
            foreseen = learning and expected is not None and expected.certainty >= 1.0 and \
                step.reward < 0 and expected.reward == step.reward and \
                expected.inventory == step.inventory_after
            self.hypothesizer.learn(self.knowledge, learned, self.codebook, self.focus,
                                    applied, self._floor(), foreseen)
            if self.config.vouched_moves and learning and \
                    self._no_slip_made(step, way, shift, decided_with, was_at, observation.agent):
                done = self.knowledge.last_step
                self._vouched.update(done.made, done.confirmed, done.relied)
        else:
            self.knowledge.last_step = StepLearning()
        self.last_step = step
        return step

    def _other_action_seen(self, step: StepChanges, expected: Prediction,
                           predictor: Predictor, start: Prediction,
                           shift: tuple[int, int]) -> Optional[str]:
        """The action the step went as, where the chosen action's prediction (``expected``,
        from ``start``) failed about the agent itself and another action's prediction from
        the same state came true on every cell seen, changing one of the cells that failed (or,
        with ``still_slips``, leaving the agent where it was for certain; or, with
        ``slips_by_moves``, that moved the agent by ``shift`` as that action usually does);
        None where there is none."""
        attended = step.attended
        height, width = attended.shape
        inner = (slice(PAD, PAD + height), slice(PAD, PAD + width))
        seen = step.after[inner]
        shape = self.belief.grid.shape
        unflat = self.belief.unflat
        chosen = self._expected_grid[inner]
        failed = attended & (chosen != UNKNOWN) & (chosen != seen)
        me = self.codebook.codes.get(self.focus.value or "")
        about_me = failed & ((chosen == me) | (seen == me))
        if not about_me.any() and expected.reward == step.reward and \
                expected.inventory == step.inventory_after:
            return None  # what the agent did went as foreseen (a cat may not have)
        # with ``still_slips``: a certain move that left the agent where it was went as an
        # action certainly foreseen to leave it there (a step into the wall, or staying put
        # while the ball rolls on), though that action changes none of the cells that failed
        still = self.config.still_slips and self._slips > 0 and shift == (0, 0) and \
            about_me.any() and expected.certainty >= 1.0
        stood_still = still and step.nothing_happened
        for other in self.spec.actions:
            if other == step.action:
                continue
            predicted = predictor.predict(start.cells, start.anchors, start.inventory, other)
            if predicted is None:
                if stood_still and predictor.foresees_nothing(
                        start.cells, start.anchors, start.inventory, other):
                    return other  # nothing changed, as this action certainly foresees
                continue
            if predicted.reward != step.reward or predicted.inventory != step.inventory_after:
                continue
            grid = np.frombuffer(predicted.cells, dtype=np.uint8).reshape(shape)[inner]
            known = attended & (grid != UNKNOWN)
            if np.array_equal(grid[known], seen[known]) and (
                    (still and predicted.certainty >= 1.0) or any(
                        failed[at] for at in map(unflat, predicted.changed)
                        if 0 <= at[0] < height and 0 <= at[1] < width)):
                return other
        return self._moved_as_another(step.action, shift) if self.config.slips_by_moves \
            else None

    def _no_slip_made(self, step: StepChanges, way: Optional[tuple[int, int]],
                      shift: tuple[int, int], decided_with: Optional[tuple],
                      was_at: tuple[int, int], now_at: tuple[int, int]) -> bool:
        """Whether no slip could have brought the step about: it moved the agent the ``way``
        its action is named after (``vouched_moves``), or, with ``vouched_outcomes`` once
        slips have been seen, every other action is foreseen, by rules that match in full
        where it would have left the agent, to have left it elsewhere than it is seen (up
        into the wall, where a slip to any other move would have moved the agent), or to
        have changed the values otherwise, or for certain to change nothing where something
        changed. How often those rules have come true does not matter here: a slip to that
        action would still most likely have shown."""
        if way is not None and shift == way:
            return True
        if not self.config.vouched_outcomes or self._slips == 0 or decided_with is None:
            return False
        _, predictor, start = decided_with
        before, after = self.belief.flat(was_at), self.belief.flat(now_at)
        seen = step.after.ravel()
        for other in self.spec.actions:
            if other == step.action:
                continue
            predicted = predictor.predict(start.cells, start.anchors, start.inventory, other)
            if predicted is None:
                if step.nothing_happened or not predictor.foresees_nothing(
                        start.cells, start.anchors, start.inventory, other):
                    return False  # it might have gone so, or nothing says how it would go
                continue
            if predicted.reward != step.reward or predicted.inventory != step.inventory_after:
                continue
            best = predicted.best or {}
            if not any(predicted.cells[cell] != seen[cell] and cell in best and
                       best[cell][0][0] >= 1.0 for cell in (before, after)):
                return False  # a slip to it might have left the agent as it is seen
        return True

    def _as_done(self, step: StepChanges, action: str, predictor: Optional[Predictor],
                 start: Optional[Prediction]
                 ) -> tuple[StepChanges, Optional[dict[tuple[int, int], Rule]]]:
        """The step as one of ``action``, and the rules that action's prediction applied
        where it was decided (from ``start``; none where no prediction was made), for
        learning from a slip that went as it."""
        predicted = None if predictor is None or start is None else \
            predictor.predict(start.cells, start.anchors, start.inventory, action)
        if predicted is None:
            return step.as_done(action, None), None
        grid, applied, unsure, _ = self._read(predicted)
        return step.as_done(action, grid, unsure), applied

    def _moved_off_line(self, action: str, shift: tuple[int, int]) -> Optional[str]:
        """The move named after the way the agent went, where a move named after another way
        took it one cell that way, and has not taken it there at least as often as the way
        it is named after: a slip, seen as one from the very first step, before any rule
        could foresee where the agent should have gone."""
        way = DIRECTION.get(action)
        if way is None or shift == way or shift not in DIRECTION.values():
            return None
        made = self._all_moves[action]  # this step included
        if made[shift] - 1 >= max(made[way], 1):
            return None
        return next((other for other in self.spec.actions if DIRECTION.get(other) == shift),
                    None)

    def _moved_as_another(self, action: str, shift: tuple[int, int]) -> Optional[str]:
        """Once the world has been seen to slip: the action whose usual move the agent made,
        where that move is not what the chosen action does most of the times it moves the
        agent. It finds the slips no rule foresaw, because the agent knows too little of
        where it went (with a key in hand, say, where each move is learned again). With
        ``wayless_slips``, for an action named after no way (pong's stay) the times it left
        the agent where it was count too: it is not a move that is often blocked."""
        if self._slips == 0:
            return None
        made = self._all_moves[action]
        wayless = self.config.wayless_slips and action not in DIRECTION
        if shift == (0, 0) or 2 * made[shift] > sum(n for s, n in made.items()
                                                    if wayless or s != (0, 0)):
            return None
        for other in self.spec.actions:
            usual = self._moves.get(other)
            if other != action and usual and usual.most_common(1)[0][0] == shift:
                return other
        return None

    def _track_gains(self, observation: Observation) -> None:
        """The reward rate, the last gain, whether plans to a gain are overdue, and whether a
        loss has ended an episode."""
        self._steps += 1
        reward, last = observation.reward, self.last_decision
        self._gained += reward
        if reward > 0:
            self._last_gain = self.belief.time
        if reward > 0 or last is None or last.behaviour != "ACHIEVE" or len(last.plan) == 1 \
                or (self.config.slips_excuse and self.slipped is not None):
            self._overdue = None  # a slip put the plan behind: the next one promises anew
        elif self._overdue is None:
            self._overdue = self._steps - 1 + len(last.plan)
        if reward < 0 and observation.episode_end and not observation.timed_out:
            self.knowledge.losses_end_episodes = True

    def _track_focus(self, step: StepChanges) -> None:
        """What the step shows of the values that deserve attention: which are focus values,
        and which have been seen to change (``_met``)."""
        belief = self.belief
        self.focus.update(belief.inner, step.changed, self.codebook, belief.agent)
        if step.changed.any():
            inner = step.before[PAD:PAD + belief.height, PAD:PAD + belief.width]
            changing = set(inner[step.changed].tolist())
            self._met.update(changing)
            self._changing.update(changing)

    # --- planning and acting --------------------------------------------------------------
    def predictor(self) -> Predictor:
        last = self.last_step
        nothing = last is not None and last.nothing_happened and not (
            self.config.sights_unstick and last.showed_new)
        if self.config.doubt_overdue_plans and self._overdue is not None and \
                self._steps > self._overdue:
            nothing = True  # plans to a gain keep failing: try without each unsure belief
        rules = self.knowledge.usable(self.config, self.rng, nothing)
        places = self.knowledge.places
        codes = self.codebook.codes
        focus_codes = [codes[g] for g in self.focus.members if g in codes]
        objective = self._objective_codes()
        self_code = codes.get(self.focus.value or "")
        config = self.config
        doubtful = self._doubtful(rules)
        walked_into = frozenset(self._walked_into) if config.untried_arrivals else None
        made_of = signature(rules, codes, frozenset(focus_codes), objective, self_code,
                            config.world_curiosity, config.encounter_curiosity, doubtful,
                            walked_into)
        if self._predictor is not None and self._predictor.signature == made_of:
            self._predictor.remember = True  # the rules hold still: its searches repeat
            return self._predictor  # it predicts what a new one would, and remembers more
        holds_for = (self_code, self.belief.padded_width)
        previous = self._predictor
        if self._compiled[0] != holds_for or len(self._compiled[1]) > COMPILED_LIMIT:
            self._compiled = (holds_for, {})
            previous = None
        self._predictor = Predictor(rules, codes, self.belief.padded_width, focus_codes,
                                    objective, where=self.belief.flat, self_code=self_code,
                                    world_curiosity=config.world_curiosity,
                                    encounter_curiosity=config.encounter_curiosity,
                                    made_of=made_of, doubtful=doubtful,
                                    agent_persists=config.agent_persists,
                                    compiled_parts=self._compiled[1],
                                    encounters_in_the_way=config.encounters_in_the_way,
                                    walked_into=walked_into,
                                    stays_unless_placed=config.stays_unless_placed,
                                    borrowed_loads=config.borrowed_loads,
                                    previous=previous, places=places)
        return self._predictor

    def _objective_codes(self) -> Optional[tuple[int, int, int]]:
        """The level's objective as the predictor reads it: the two codes, and the offset in
        the padded map from the first to the second; None without one, or before both of its
        glyphs have been seen."""
        if self.spec.objective is None:
            return None
        codes = self.codebook.codes
        first, second, (dr, dc) = self.spec.objective
        if first not in codes or second not in codes:
            return None
        return codes[first], codes[second], dr * self.belief.padded_width + dc

    def _as_objective_made(self, step: StepChanges, expected: Prediction) -> StepChanges:
        """The step as ``expected`` had it at the cells where it foresaw the objective come
        about, where everything else went as foreseen: once made, the arrangement is the
        level's to take away (the cup reappears elsewhere), and what the level does then is
        not what the action did. A cell where an object of the objective appeared is taken
        as foreseen too (the cup reappearing beside the agent's way is not the move's doing)."""
        objective = self._objective_codes()
        if objective is None or self._expected_grid is None:
            return step
        first, second, offset = objective
        cells, width = expected.cells, self.belief.padded_width
        height, inner_width = step.attended.shape
        made = {}  # the objective's cells as foreseen: padded flat index -> (row, column)
        for cell in expected.changed:
            if cells[cell] == first and cells[cell + offset] == second:
                pair = (cell, cell + offset)
            elif cells[cell] == second and cells[cell - offset] == first:
                pair = (cell - offset, cell)
            else:
                continue
            for flat in pair:
                r, c = flat // width - PAD, flat % width - PAD
                if 0 <= r < height and 0 <= c < inner_width and step.attended[r, c]:
                    made[flat] = (r, c)
        if not made:
            return step
        inner = (slice(PAD, PAD + height), slice(PAD, PAD + inner_width))
        was, seen, foreseen = step.before[inner], step.after[inner], self._expected_grid[inner]
        differs = step.attended & (foreseen != UNKNOWN) & (foreseen != seen)
        for r, c in made.values():
            differs[r, c] = False
        ours = (first, second)
        appeared = np.isin(seen, ours) & ~np.isin(was, ours) & (foreseen == was)
        if (differs & ~appeared).any():
            return step  # more went otherwise than the objective (and where it reappeared)
        after, changed, mismatched = step.after.copy(), step.changed.copy(), \
            step.mismatched.copy()
        unsure = set(self._unsure)
        # where it was made, as foreseen; where it reappeared, as the action left the cell
        redone = [(r, c, cells[flat]) for flat, (r, c) in made.items()]
        redone += [(r, c, foreseen[r, c]) for r, c in np.argwhere(differs).tolist()]
        for r, c, value in redone:
            after[r + PAD, c + PAD] = value
            changed[r, c] = step.before[r + PAD, c + PAD] != value
            mismatched[r, c] = (r, c) in unsure  # foreseen only in part, it is still learned
        return replace(step, after=after, changed=changed, mismatched=mismatched)

    def confirmations_needed(self) -> int:
        """How often a rule must have come true before the agent relies on it for certain:
        once in a world that has never been seen to slip; under slips seen at a rate ``p``, as
        often as it takes for ``p`` to that power (the odds that every confirmation was a
        slip) to fall to ``fluke_odds``."""
        if not self.config.doubt_under_noise or self._slips == 0:
            return 1
        rate = self._slips / self._checked
        needed = 1
        while rate ** needed > self.config.fluke_odds and needed < self.config.evidence_cap:
            needed += 1
        return needed

    def _doubtful(self, rules: list[tuple[Rule, float]]) -> Optional[dict[Rule, float]]:
        """The rules confirmed too seldom to be relied on for certain, each with its truth
        expectation: the most certain a prediction by it can be."""
        needed = self.confirmations_needed()
        if needed <= 1:
            return None
        evidence, relied, vouched = self.knowledge.rules, self.knowledge.relied, self._vouched
        return {rule: expectation for rule, expectation in rules
                if rule not in vouched
                and max(evidence[rule].positive, 1 + relied.get(rule, 0)) < needed} or None

    def present(self, predictor: Predictor) -> Prediction:
        """The current belief as the planner's starting state."""
        belief = self.belief
        inner = belief.inner
        held = None
        for code in predictor.focus_codes:
            if held is None:
                held = inner == code
            else:
                held |= inner == code
        anchors = () if held is None else \
            tuple(belief.flat(divmod(i, belief.width)) for i in np.flatnonzero(held).tolist())
        return Prediction(belief.cells(), anchors, belief.inventory, 1.0, 0.0, False)

    def model(self) -> tuple[Predictor, Prediction]:
        """The predictor and the present state the next decision plans with: made once per
        observation, so that looking into it (imagining, walking a plan) changes nothing."""
        if self._model is None or self._model[0] != self._observed:
            predictor = self.predictor()
            self._model = (self._observed, predictor, self.present(predictor))
        return self._model[1], self._model[2]

    def imagine(self, action: str) -> Optional[Prediction]:
        """The state the agent expects after ``action`` from the present, without acting."""
        predictor, start = self.model()
        return predictor.predict(start.cells, start.anchors, start.inventory, action,
                                 explain=True)

    def imagine_plan(self, actions: tuple[str, ...]) -> list[Optional[Prediction]]:
        """The expected state after each action of a plan in turn; None once it cannot be
        foreseen."""
        predictor, state = self.model()
        states: list[Optional[Prediction]] = []
        for action in actions:
            following = predictor.predict(state.cells, state.anchors, state.inventory, action,
                                          explain=True)
            states.append(following)
            if following is None:
                states.extend([None] * (len(actions) - len(states)))
                break
            state = following
        return states

    def take(self, action: str) -> Decision:
        """A person's choice of action: the agent expects what it would of its own and learns
        from what follows as from its own step."""
        if action not in self.spec.actions:
            raise ValueError(f"unknown action {action!r}")
        expected = self.imagine(action)
        self._remember_expectation(expected, action, self.model()[0])
        certainty = expected.certainty if expected is not None else 1.0
        decision = Decision(action, MANUAL, (action,), expected, expected, certainty, 0)
        self.last_decision = decision
        return decision

    def decide(self) -> Decision:
        """Choose the next action: the first of a plan, or a babble."""
        with paused_collection():
            return self._decide()

    def _decide(self) -> Decision:
        predictor, start = self.model()
        kept = self._unchanged_plan(predictor, start)
        if kept is not None:
            behaviour, plan = kept
            states = 0
        else:
            behaviour, plan, states = self._search(predictor, start)
            self._planned_with = predictor.signature
        if plan is None:
            action = self._babble(predictor, start)
            actions: tuple[str, ...] = (action,)
        else:
            actions = plan.actions
            action = actions[0]
        expected = predictor.predict(start.cells, start.anchors, start.inventory, action,
                                     explain=True)
        self._remember_expectation(expected, action, predictor)
        certainty = expected.certainty if expected is not None else 1.0
        decision = Decision(action, behaviour, actions if plan else (action,), expected,
                            plan.final if plan else expected, certainty, states)
        self.last_decision = decision
        return decision

    def _babble(self, predictor: Predictor, start: Prediction) -> str:
        """A random action: with ``safe_babble``, one of those the rules foresee no loss
        of, where some are and some are not; where every action is foreseen to lose, with
        ``weakest_loss_babble``, one of those whose loss is the least established
        (:meth:`_loss_backing`). Otherwise, and without them, one of all of them, drawn as
        the paper's agent draws it."""
        actions = self.spec.actions
        if self.config.safe_babble:
            safe = []
            doubts: dict[str, float] = {}
            for action in actions:
                predicted = predictor.predict(start.cells, start.anchors, start.inventory, action)
                if predicted is None or not predicted.avoided:
                    safe.append(action)
                elif self.config.weakest_loss_babble:
                    doubts[action] = self._loss_backing(predicted)
            if safe and len(safe) < len(actions):
                actions = tuple(safe)
            elif not safe and doubts:
                weakest = min(doubts.values())
                actions = tuple(action for action in actions if doubts[action] == weakest)
        return actions[int(self.rng.integers(len(actions)))]

    def _loss_backing(self, predicted: Prediction) -> float:
        """How well established the loss a prediction foresees is: the truth expectation of
        the best-established rule behind it that foresees a loss."""
        rules = self.knowledge.rules
        backing = 0.0
        for _, compiled, *_ in (predicted.best or {}).values():
            if compiled.rule.reward < 0:
                evidence = rules.get(compiled.rule)
                if evidence is not None and evidence.expectation > backing:
                    backing = evidence.expectation
        return backing

    def _ages(self) -> list[int]:
        """How long ago each cell of the padded map was seen, flat (``now + 1`` where never;
        with ``stale_after_gain``, ``now`` where not since the last gain)."""
        last_seen = np.full(self.belief.grid.shape, -1, dtype=np.int64)
        last_seen[PAD:-PAD, PAD:-PAD] = self.belief.last_seen
        now = self.belief.time
        stale_before = self._last_gain if self.config.stale_after_gain else -1
        return np.where(last_seen < stale_before, now, now - last_seen).ravel().tolist()

    def _age_function(self, ages: Optional[list[int]] = None,
                      reached: Optional[set[int]] = None) -> Callable[[Prediction], int]:
        """How long ago the agent's cell in a predicted state was seen: what exploring seeks
        (``ages``: :meth:`_ages`, where already worked out). The cells the agent stands in in
        the states it is asked of go into ``reached``, where given."""
        agent_code = self.codebook.codes.get(self.focus.value or "", -1)
        if ages is None:
            ages = self._ages()
        if reached is None:
            reached = set()

        def age(state: Prediction) -> int:
            cells = state.cells
            oldest = 0
            for a in state.anchors:
                if cells[a] == agent_code:
                    reached.add(a)
                    if ages[a] > oldest:
                        oldest = ages[a]
            return oldest
        return age

    def _unchanged_plan(self, predictor: Predictor,
                        start: Prediction) -> Optional[tuple[str, Plan]]:
        """The rest of the last plan, if nothing it rested on has changed: the same rules
        (``Predictor.signature``) and the world exactly as foreseen, no cell seen otherwise
        and none newly seen. Then a search would find it again, but for ties between equally
        good plans and the edges of its bounds. An exploring plan is kept only while the
        place it goes to has not been seen since; none is kept once a step gained or lost.

        A plan to a gain is kept through changes in how sure the agent is of its rules, so
        long as the plan still gets there for certain: only a shorter way could replace it.
        Other plans are kept only while the rules rank as they did, since a change in which
        rule wins a tie can bring a gain within reach that a search would prefer."""
        last = self.last_decision
        if not self.config.keep_unchanged_plans or last is None or len(last.plan) < 2 or \
                last.behaviour not in ("ACHIEVE", "CURIOUS", "EXPLORE") or \
                not self._premises_hold(predictor, same_ranks=last.behaviour != "ACHIEVE"):
            return None
        rest = last.plan[1:]
        final = _follow(predictor, start, rest)
        if final is None:
            return None
        if last.behaviour == "ACHIEVE":
            return ("ACHIEVE", Plan(rest, final, final.reward)) if final.desired else None
        if last.behaviour == "CURIOUS":
            return ("CURIOUS", Plan(rest, final, final.certainty)) \
                if final.certainty < self.config.curiosity_ceiling else None
        gained = self._age_function()(final)
        return ("EXPLORE", Plan(rest, final, gained)) \
            if final.certainty >= 1.0 and gained > 0 else None

    def _premises_hold(self, predictor: Predictor, same_ranks: bool) -> bool:
        """Whether the last search's premises still hold: the same rules (in the same order
        of expectation, with ``same_ranks``), and a last step that went exactly as foreseen,
        every cell of the map included, with no change in the values."""
        if self._planned_with is None or self.last_step is None or self._expected_grid is None:
            return False
        rule_set, ranks = self._planned_with
        now_rules, now_ranks = predictor.signature
        if now_rules != rule_set or (same_ranks and now_ranks != ranks):
            return False
        step, expected = self.last_step, self.last_decision.expected
        return expected is not None and expected.inventory == self.belief.inventory and \
            step.values_after == step.values_before and \
            np.array_equal(self._expected_grid, self.belief.grid)

    def _stalest(self, predictor: Predictor, ages: list[int]) -> Optional[int]:
        """With ``brief_exploring``, where nothing has changed since a search that found
        nothing worth following and the world does not move by itself: the greatest age a
        place to explore can have now (that of the cells the last whole search reached)."""
        if not (self.config.brief_exploring and self._searched_out) or predictor.world_moves \
                or not self._premises_hold(predictor, same_ranks=True):
            return None
        if self._reached is None:
            return max(ages)
        return max((ages[cell] for cell in self._reached), default=0)

    def _search(self, predictor: Predictor,
                start: Prediction) -> tuple[str, Optional[Plan], int]:
        """Search for a plan, and choose among what it found. Where :meth:`_stalest` gives an
        age, the search stops at the first place to explore that has it, and no search
        without caution follows (under the same premises it would find nothing again)."""
        config = self.config
        ages, reached = self._ages(), set()
        age = self._age_function(ages, reached)
        stalest = self._stalest(predictor, ages)
        caution = self.caution(predictor)
        orders = self._cheapest_first() if config.cheap_ties else None
        self._worth = self._sight_worth() if config.curious_sights else None
        found = self._plans(predictor, start, age, caution, orders, stalest=stalest)
        whole = not found.cut
        if not whole:
            self._reached = None
        elif not found.settled:
            self._reached = frozenset(reached)
        if caution is not None and caution.refused and not self._worth_following(found) and (
                config.bold_in_moving_worlds or not (found.cut and predictor.world_moves)) \
                and stalest is None:
            # no experiment is left that can be undone: one that cannot is better than none
            # (a box is placed on its target only by a push nothing can take back)
            bold = self._plans(predictor, start, age, None, orders)
            if self._worth_following(bold):
                found = bold
        if config.deep_searches and found.cut and (
                not self._worth_following(found) or
                (found.stranding and config.deep_past_strands)):
            found = self._deeper(found, predictor, start, age, caution, orders)
        self._searched_out = whole and not self._worth_following(found)
        behaviour, plan = self._choose(found, predictor)
        if behaviour == "CURIOUS":
            behaviour, plan = self._keep_course(behaviour, plan, predictor, start)
        elif behaviour == "ACHIEVE":
            plan = self._keep_achieving(
                plan, predictor, start,
                caution.strands if caution is not None and config.spare_other_gains and
                config.deep_past_strands and not found.stranding else None)
        return behaviour, plan, found.states

    def _plans(self, predictor: Predictor, start: Prediction, age: Callable[[Prediction], int],
               caution: Optional[Caution], orders: Optional[dict],
               scale: int = 1, bold: bool = False,
               stalest: Optional[int] = None) -> SearchResult:
        """One search from ``start``, with ``caution``'s checks where given and ``scale``
        times the budget; ``bold``: every check but whether a gain strands another object;
        ``stalest``: see :func:`search`."""
        config = self.config
        return search(predictor, start, self.spec.actions, age, config.horizon,
                      config.queue_bound * scale, config.max_states * scale, self.loss_steps(),
                      caution.allows if caution is not None and not bold else None, orders,
                      self._previous,
                      caution.contact if caution is not None and config.wary_experiments
                      else None, config.wary_of_slips and self._slips > 0,
                      config.curiosity_ceiling if config.wary_pushes else None,
                      caution.strands if caution is not None and config.spare_other_gains
                      else None,
                      (config.curious_states, config.curiosity_ceiling,
                       config.brief_in_moving_worlds) if config.brief_curiosity else None,
                      (config.sight_window, config.sight_margin, self._worth)
                      if self._worth is not None else None, stalest)

    def _worth_following(self, found: SearchResult) -> bool:
        """Whether a search found a gain, or something worth finding out."""
        return found.achieve is not None or (
            found.curious is not None and found.curious.score < self.config.curiosity_ceiling)

    def _deeper(self, found: SearchResult, predictor: Predictor, start: Prediction,
                age: Callable[[Prediction], int], caution: Optional[Caution],
                orders: Optional[dict]) -> SearchResult:
        """With ``deep_searches``: where the search ran out of budget with nothing to gain and
        nothing to find out, the same search with ``deep_factor`` times the budget (a cup to
        bring across a wide room takes more states than a room's width). One that finds
        nothing either is not made again until the rules change, or ``deep_wait`` steps on.
        Unless ``deep_in_moving_worlds``, none is made where the rules foresee the world
        change by itself (``Predictor.world_moves``); with ``deep_only_for_gains``, none where
        no gain can come about (``Predictor.gain_possible``)."""
        config = self.config
        if predictor.world_moves and not config.deep_in_moving_worlds:
            return found  # more states would go to the world's moves, not the agent's
        if config.deep_only_for_gains and not predictor.gain_possible(start.cells):
            return found  # no gain can come about, however deep the search
        rules = predictor.signature[0]
        if self._deep_failed is not None and self._deep_failed[0] == rules and \
                self._steps - self._deep_failed[1] < config.deep_wait:
            return found
        deep = self._plans(predictor, start, age, caution, orders, config.deep_factor)
        if self._worth_following(deep) and not (found.stranding and deep.stranding):
            self._deep_failed = None
            return deep
        if found.stranding and caution is not None:
            # no gain that strands nothing, by steps that can all be undone: one may need a
            # push nothing takes back on the way (a box against a wall, then onto its target)
            bold = self._plans(predictor, start, age, caution, orders, bold=True)
            if bold.achieve is not None and not bold.stranding:
                self._deep_failed = None
                return bold
        self._deep_failed = (rules, self._steps)
        return found

    def _cheapest_first(self) -> dict[Optional[str], tuple[str, ...]]:
        """For each action before (None: none yet this episode), the actions from the fewest
        timesteps they took after it to the most (:meth:`_step_cost`); ties keep the
        environment's order."""
        actions = self.spec.actions
        cost = self._step_cost()
        return {before: tuple(sorted(actions, key=lambda action: cost(before, action)))
                for before in (None, *actions)}

    def _step_cost(self) -> Callable[[Optional[str], str], float]:
        """The mean timesteps an action has taken after an action before it; a pair not
        tried yet counts as the mean of all, and 1 before anything was tried."""
        costs = self._costs
        total = sum(spent for spent, _ in costs.values())
        count = sum(times for _, times in costs.values())
        usual = total / count if count else 1.0

        def cost(before: Optional[str], action: str) -> float:
            spent, times = costs.get((before, action), (0, 0))
            return spent / times if times else usual
        return cost

    def _note_sight(self, action: str) -> None:
        """Count the cells on the map and those in view now, where they lie from the agent,
        after ``action``."""
        belief = self.belief
        if belief.agent is None:
            return
        height, width = belief.height, belief.width
        kept = self._sights.get(action)
        if kept is None:
            shape = (2 * height - 1, 2 * width - 1)
            kept = self._sights[action] = [np.zeros(shape, dtype=np.int32),
                                           np.zeros(shape, dtype=np.int32)]
        row, col = belief.agent
        around = (slice(height - 1 - row, 2 * height - 1 - row),
                  slice(width - 1 - col, 2 * width - 1 - col))
        kept[0][around] += 1  # the cells that were on the map from there
        kept[1][around] += belief.seen_now
        view = (kept[1] * 2 >= kept[0]) & (kept[0] > 0)
        size = np.count_nonzero(view)
        self._views[action] = (view, size)
        for other, (its, its_size) in self._views.items():
            if other != action:
                shared = np.count_nonzero(view & its)
                self._view_pairs[frozenset((action, other))] = \
                    size > 0 and its_size > 0 and shared * 2 < size + its_size - shared
        self._views_differ = any(self._view_pairs.values())

    def _sight_worth(self) -> Optional[Callable[[Prediction, Prediction, tuple[str, ...]],
                                                Optional[float]]]:
        """With ``curious_sights``: what a curious plan that ends walking into a cell not
        seen yet is worth, as the cells not seen yet that its last action has mostly had in
        view where the agent ends up, per timestep of the plan (None for any other plan: its
        experiment is on a rule, not on what is there). None before any action was learned
        from, and where every action has shown about the same cells around the agent (a view
        all round it): there a step into the unseen shows a row of cells whichever it is, and
        the count at the end of a plan only says how much is unseen beyond it."""
        if not self._views_differ:
            return None  # a view all round the agent: which way it went shows no more
        belief = self.belief
        height, width, padded = belief.height, belief.width, belief.padded_width
        agent_code = self.codebook.codes.get(self.focus.value or "", -1)
        learned: list = []  # worked out at the first plan asked about (few decisions ask)

        def learn() -> None:
            views = {}
            for action, (view, _) in self._views.items():
                rows, cols = np.nonzero(view)
                views[action] = list(zip((rows - (height - 1)).tolist(),
                                         (cols - (width - 1)).tolist()))
            learned.extend((views, self._usual_moves(), self._step_cost(), self._previous))

        def where(state: Prediction) -> Optional[int]:
            cells = state.cells
            return next((a for a in state.anchors if cells[a] == agent_code), None)

        def worth(state: Prediction, final: Prediction,
                  actions: tuple[str, ...]) -> Optional[float]:
            if not learned:
                learn()
            views, ways, cost, first = learned
            action = actions[-1]
            view, way, was_at = views.get(action), ways.get(action), where(state)
            if not view or way is None or was_at is None or \
                    state.cells[was_at + way[0] * padded + way[1]] != UNKNOWN:
                return None  # not a step into a cell not seen: an experiment on a rule
            at = where(final)
            at = was_at if at is None else at
            row, col = divmod(at, padded)
            row, col = row - PAD, col - PAD
            cells = final.cells
            shown = sum(1 for dr, dc in view
                        if 0 <= row + dr < height and 0 <= col + dc < width and
                        cells[(row + dr + PAD) * padded + col + dc + PAD] == UNKNOWN)
            spent, before = 0.0, first
            for step in actions:
                spent += cost(before, step)
                before = step
            return shown / spent
        return worth

    def _usual_moves(self) -> dict[str, tuple[int, int]]:
        """For each action that has moved the agent one cell, the way it most often did."""
        return {action: seen.most_common(1)[0][0] for action, seen in self._moves.items()}

    def caution(self, predictor: Predictor) -> Optional[Caution]:
        """What tells the planner a step moves an object for good (``caution.py``); None
        when switched off, or before the agent has moved at all."""
        floor = self._floor()
        if not self.config.cautious_experiments or floor is None:
            return None
        moves = self._usual_moves()
        basis = Caution.verdict_basis(moves, self._stand_on, floor)
        kept = self._verdicts
        if kept is None or kept[0] is not predictor or kept[1] != basis:
            kept = self._verdicts = (predictor, basis, Verdicts())
        return Caution(predictor, moves, self._stand_on, floor, self._met, self._inside,
                       kept[2], self._changing if self.config.wary_pushes else (),
                       self._changing, self.config.shared_targets)

    def _floor(self) -> Optional[int]:
        """The code of what the agent most often leaves behind where it stood; None before
        it has moved (what it has learned of moving is not kept in knowledge files)."""
        return self._left_behind.most_common(1)[0][0] if self._left_behind else None

    def loss_steps(self) -> float:
        """What one point of certain loss is worth in steps when it buys a shorter way to a
        gain; 0 when no loss is worth paying.

        At a net reward of ``rate`` per step a step is worth ``rate``, so a point of loss is
        worth ``1 / rate`` steps. A loss that clears the way (a fence, gone once crossed) is
        paid once, while the way serves every later trip: within the planning horizon the
        agent expects about ``rate * horizon`` more gains, each a trip, so the point is
        spread over that many trips."""
        if not self.config.paid_shortcuts or self.knowledge.losses_end_episodes or \
                self._gained <= 0:
            return 0.0
        rate = self._gained / self._steps
        return 1.0 / (rate * rate * self.config.horizon)

    def applied_rules(self) -> list[Rule]:
        """The rules the last step's expectation was made with."""
        return list(self._applied.values()) if self._applied else []

    def rows_of(self, state: Optional[Prediction]) -> list[str]:
        """A predicted state as glyph rows, for people watching."""
        return self.belief.rows(None if state is None else state.cells)

    def _rest_of_last(self, behaviour: str) -> Optional[tuple[str, ...]]:
        """What is left of the last decision's plan, if it was a plan of ``behaviour``."""
        last = self.last_decision
        if last is None or last.behaviour != behaviour or len(last.plan) < 2:
            return None
        return last.plan[1:]

    def _keep_achieving(self, plan: Plan, predictor: Predictor, start: Prediction,
                        strands: Optional[Callable[[Prediction, Prediction], bool]] = None
                        ) -> Plan:
        """Go on with the last plan to a gain while it still gets there certainly and no later
        than the new one: between two equally short ways the first found can change with
        every step (a cat walking beside them), and switching each step walks in circles.
        (A rest that gained before its end would be longer than the new plan.) With
        ``strands`` (the new plan strands no other object): not where the last plan's gain
        strands one, as the search now sees it."""
        rest = self._rest_of_last("ACHIEVE")
        if rest is None or len(rest) > len(plan.actions) or rest == plan.actions:
            return plan
        before = _follow(predictor, start, rest[:-1]) if len(rest) > 1 else start
        final = _follow(predictor, before, rest[-1:]) \
            if before is not None and before.certainty >= 1.0 else None
        if final is None or not final.desired or (
                strands is not None and strands(before, final)):
            return plan
        return Plan(rest, final, final.reward)

    def _keep_course(self, behaviour: str, plan: Optional[Plan], predictor: Predictor,
                     start: Prediction) -> tuple[str, Optional[Plan]]:
        """Go on with the last curious plan while the world does what it
        predicted and the rules still foresee it: in a world that moves by itself (a cat), the
        shortest way to an uncertain moment changes every step, and replanning each step
        would only dither between them."""
        rest = self._rest_of_last("CURIOUS")
        step, last = self.last_step, self.last_decision
        if rest is None or step is None or step.mismatched.any() or last.expected is None or \
                last.expected.inventory != self.belief.inventory:
            return behaviour, plan
        final = _follow(predictor, start, rest)
        if final is None or final.certainty >= self.config.curiosity_ceiling:
            return behaviour, plan
        return "CURIOUS", Plan(rest, final, final.certainty)

    def _choose(self, found: SearchResult, predictor: Predictor) -> tuple[str, Optional[Plan]]:
        if found.achieve is not None:
            return "ACHIEVE", found.achieve
        untried = any(not predictor.knows(action, self.belief.inventory)
                      for action in self.spec.actions)
        curious = found.curious
        if curious is not None and curious.score < self.config.curiosity_ceiling:
            if not untried or self.rng.random() >= self.config.babble_share:
                return "CURIOUS", curious
            return "BABBLE", None
        if found.explore is not None and found.explore.score > 0:
            return "EXPLORE", found.explore
        return "BABBLE", None

    def _remember_expectation(self, expected: Optional[Prediction], action: str,
                              predictor: Predictor) -> None:
        if expected is None:
            self._expected_grid = self.belief.grid.copy()
            self._applied, self._unsure, self._foreseen = None, [], []
        else:
            self._expect(expected)
        if self.config.learn_no_change and faces_a_way(action) \
                and not predictor.knows(action, self.belief.inventory):
            # an action done facing a way (put down to the left) that no rule says anything
            # of yet, under what the agent carries: whatever follows is news, a step that
            # changes nothing too (putting something down against a wall), so the agent's
            # cell and the one it acts toward are taken in as if mispredicted. A move needs
            # none of this: it has a rule from its first step that went anywhere
            row, col = self.belief.agent
            drow, dcol = DIRECTION[direction_word(action)]
            self._unsure = self._unsure + [
                cell for cell in ((row, col), (row + drow, col + dcol))
                if cell not in self._unsure]

    def _expect(self, expected: Prediction) -> None:
        self._expected_grid, self._applied, self._unsure, self._foreseen = self._read(expected)

    def _read(self, predicted: Prediction) -> tuple[np.ndarray, dict[tuple[int, int], Rule],
                                                    list[tuple[int, int]],
                                                    list[tuple[int, int]]]:
        """A prediction as what is learned against: its map, the rule it applied at each
        cell, and the cells it foresaw only in part and those it foresaw for certain."""
        grid = np.frombuffer(predicted.cells, dtype=np.uint8).reshape(self.belief.grid.shape)
        unflat = self.belief.unflat
        applied = predicted.applied or {}
        return (grid, {unflat(cell): compiled.rule for cell, (compiled, _) in applied.items()},
                [unflat(cell) for cell, (_, score) in applied.items() if score < 1.0],
                [unflat(cell) for cell, (_, score) in applied.items() if score >= 1.0])


def _follow(predictor: Predictor, start: Prediction,
            actions: tuple[str, ...]) -> Optional[Prediction]:
    """The state a plan ends in, if every step is foreseen, none into a loss, and all but the
    last certainly; else None."""
    state = start
    for number, action in enumerate(actions, start=1):
        state = predictor.predict(state.cells, state.anchors, state.inventory, action)
        if state is None or state.avoided or (number < len(actions) and state.certainty < 1.0):
            return None
    return state
