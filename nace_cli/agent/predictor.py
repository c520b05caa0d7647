"""Predictor: the next state of the whole map for an action, with how certain that is.

Rules are anchored on *focus cells* (cells whose value has been unique in the map: the agent,
a ball, a cat, ...): a rule about the agent only where the agent is, any other rule where one
of its preconditions on a focus value is met. There it is scored by the share of its
preconditions that hold (the match value M(r, c) of the paper).
For each focus cell, the rules that reach the highest score found around it are applied, each
at the cell where it matched, the best rule per cell (more preconditions, then the rule whose
failed preconditions lie farther from the cell, then truth expectation break ties). The
prediction's certainty is the lowest score of an applied rule about the agent (of any applied
rule, with ``world_curiosity``), so that the agent is unsure of a state exactly when some rule
it relied on matched only in part.

The contribution of one focus cell depends only on the few cells its rules read; it is cached
under those cells, so the planner, which asks for thousands of predictions a step, mostly looks
results up instead of matching rules.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from operator import itemgetter
from typing import Callable, Iterable, Optional

from nace_cli.agent.rules import Rule
from nace_cli.agent.state import UNKNOWN

CACHE_LIMIT = 200_000
MEMO_LIMIT = 20_000
"""Most states whose predictions a predictor keeps to look up, and most choices a bucket of
rules keeps (:attr:`AnchorGroup.buckets`); past it, each starts over."""
MISSING = object()
"""What a memo lookup gives for a prediction not made yet (None is a prediction: no change)."""
STILL = object()
"""What ``predict_anew`` gives, when asked, where the rules foresee for certain that nothing
changes (:meth:`Predictor.foresees_nothing`)."""
BORROWED_CERTAINTY = 0.5
"""The most certain a prediction made with the rules of another load can be: as likely to
hold as not, so that the agent goes and tries the action under its new load."""


@dataclass(frozen=True)
class CompiledRule:
    """A rule in the predictor's terms: flat offsets and glyph codes."""

    rule: Rule
    order: int
    """The rule's place among the rules, which breaks ties: the earlier rule wins. Only its
    order among the rules of its action and load counts (no others are ever compared), so
    any increasing numbering of the rules will do (``Predictor``'s ``places``)."""
    conditions: tuple[tuple[int, int], ...]
    result: int
    expectation: float
    where: Optional[int]
    reach: tuple[int, ...]
    """How far each precondition lies from the rule's cell, in steps."""
    own: Optional[int] = None
    """For rules not about the agent: the value their own cell must hold to be considered."""
    sources: tuple[tuple[int, int], ...] = ()
    """For rules not about the agent that bring an object into their cell: where it comes
    from (the cat above a cell a cat walks into)."""
    doubt: float = 1.0
    """The most certain a prediction by this rule can be: below 1 for a rule confirmed too
    seldom to rule out that its confirmations were all slips."""
    inert: bool = False
    """The rule foresees only that a cell other than the agent's stays as it is (a wall the
    agent walks away from): it can keep a guess off its own cell, but it says nothing about
    the rest of the step."""
    about_self: bool = True
    """Whether a precondition is on the agent: the agent's doing, not the world's."""
    layouts: dict = field(default_factory=dict, compare=False, repr=False)
    """For each precondition, by its offset: how the rule's cells lie around it when it is
    the anchor (:func:`_layout`)."""

    size: int = field(init=False)
    """How many preconditions the rule has (kept, not counted: ranking reads it constantly)."""
    checks: tuple[tuple[int, int, int], ...] = field(init=False, repr=False)
    """Each precondition as ``(offset, code, reach)``, as matching reads them."""
    ceiling: tuple = field(init=False, repr=False)
    """The rank the rule has where it matches in full, the best it can have anywhere."""
    changes_values: bool = field(init=False, repr=False, compare=False)
    """Whether the rule foresees a reward or a change of the inventory (kept, as ``size``)."""

    def __init__(self, rule: Rule, order: int, conditions: tuple[tuple[int, int], ...],
                 result: int, expectation: float, where: Optional[int],
                 reach: tuple[int, ...], own: Optional[int] = None,
                 sources: tuple[tuple[int, int], ...] = (), doubt: float = 1.0,
                 inert: bool = False, about_self: bool = True,
                 layouts: Optional[dict] = None) -> None:
        # written out rather than generated, as ``Rule.__init__`` is: a predictor compiles
        # every rule whose weight changed since the one before
        put = object.__setattr__
        put(self, "rule", rule)
        put(self, "order", order)
        put(self, "conditions", conditions)
        put(self, "result", result)
        put(self, "expectation", expectation)
        put(self, "where", where)
        put(self, "reach", reach)
        put(self, "own", own)
        put(self, "sources", sources)
        put(self, "doubt", doubt)
        put(self, "inert", inert)
        put(self, "about_self", about_self)
        put(self, "layouts", {} if layouts is None else layouts)
        size = len(conditions)
        put(self, "size", size)
        put(self, "checks", tuple((delta, code, far) for (delta, code), far
                                  in zip(conditions, reach, strict=True)))
        put(self, "ceiling", (1.0, size, 0, expectation, -order))
        put(self, "changes_values", rule.changes_values())


class AnchorGroup:
    """The rules of one action and inventory that can be anchored on one glyph."""

    def __init__(self, padded_width: int, counts: bool = True) -> None:
        self.counts = counts
        """Whether how well these rules match counts toward the prediction's certainty."""
        self.entries: list[tuple[int, CompiledRule]] = []
        self.width = padded_width
        self.row_span = [0, 0]
        self.col_span = [0, 0]
        self.others: set[int] = set()

    def add(self, anchor: int, compiled: CompiledRule) -> None:
        self.entries.append((anchor, compiled))
        col_low, col_high, row_low, row_high, others = compiled.layouts[anchor]
        col_span, row_span = self.col_span, self.row_span
        if col_low < col_span[0]:
            col_span[0] = col_low
        if col_high > col_span[1]:
            col_span[1] = col_high
        if row_low < row_span[0]:
            row_span[0] = row_low
        if row_high > row_span[1]:
            row_span[1] = row_high
        if others:
            self.others.update(others)

    def freeze(self, earlier: Optional["AnchorGroup"] = None) -> None:
        """Fix the footprint: the cells around an anchor that this group's rules read, as a
        row slice ``[a:b]``, a column slice ``[c:d:w]`` and any other cells (offsets).
        ``earlier``: the group of the same action, load and value in the predictor before,
        made under the same setting; each of its buckets whose rules are the very ones of a
        bucket here, in the same places, is taken over with what it has worked out."""
        w = self.width
        self.footprint = (self.col_span[0], self.col_span[1] + 1, self.row_span[0] * w,
                          self.row_span[1] * w + 1, w, tuple(sorted(self.others)))
        """``(a, b, c, d, w, others)``: the footprint's slices and other offsets, as a
        prediction reads them."""
        self.unpacked = tuple(
            (anchor, -anchor, compiled, compiled.where, compiled.own, compiled.ceiling,
             compiled.checks, compiled.result, compiled.size)
            for anchor, compiled in self.entries)
        """The entries with what matching reads of each rule at hand, in the same order."""
        self.taken_over = 0
        """How many buckets were taken over from ``earlier``."""
        self.buckets = None if any(entry[3] is not None for entry in self.unpacked) else \
            self._buckets(earlier.buckets if earlier is not None else None)
        """The entries by the cell they predict, for :func:`_score_around` (None where some
        rule holds at one place only: then every entry is screened as it comes). Each bucket
        is ``(anchor, relative, plain, by_own, screened)``: the rules to match where the
        cell holds a value none of them needs for its own (``plain``), or where it holds
        ``value`` (``by_own[value]``), each as ``(first, entries)``, the entries ranked by
        the best they can be (:attr:`CompiledRule.ceiling`), ``first`` the place in
        :attr:`unpacked` of the first of them; and every entry, in its place, screened one
        by one where the agent stands on the cell (``screened``: their places, and they).
        Then what reads, from :attr:`window`, the cells around the anchor that they read
        (``footprint``), what was found for each value of those cells (``known``), since
        nothing else decides it, and those cells as offsets from the anchor."""

    def _buckets(self, earlier: Optional[tuple]) -> tuple:
        by_anchor: dict[int, list[tuple[int, tuple]]] = {}
        for index, entry in enumerate(self.unpacked):
            by_anchor.setdefault(entry[0], []).append((index, entry))

        def ranked(chosen: list[tuple[int, tuple]]) -> Optional[tuple[int, tuple]]:
            if not chosen:
                return None
            return (min(index for index, _ in chosen),
                    tuple(sorted((entry for _, entry in chosen), key=lambda entry: entry[5],
                                 reverse=True)))

        buckets = []
        before = {bucket[0]: bucket for bucket in earlier} if earlier else {}
        for anchor, indexed in by_anchor.items():
            old = before.get(anchor)
            if old is not None and old[4][0] == tuple(index for index, _ in indexed) and all(
                    entry[2] is had[2] for (_, entry), had in zip(indexed, old[4][1])):
                bucket = old  # the same rules in the same places: the same choices
                self.taken_over += 1
            else:
                plain = [(index, entry) for index, entry in indexed if entry[4] is None]
                owns = {entry[4] for _, entry in indexed if entry[4] is not None}
                by_own = {value: ranked(plain + [(index, entry) for index, entry in indexed
                                                 if entry[4] == value]) for value in owns}
                read = {-anchor + delta for _, entry in indexed for delta, _, _ in entry[6]}
                bucket = (anchor, -anchor, ranked(plain), by_own,
                          (tuple(index for index, _ in indexed),
                           tuple(entry for _, entry in indexed)),
                          None, {}, tuple(sorted(read | {-anchor})))
            buckets.append(bucket)
        low = min(bucket[7][0] for bucket in buckets)
        self.window = (low, max(bucket[7][-1] for bucket in buckets) + 1)
        """The cells around an anchor that some bucket reads, as a slice ``[a:b]``."""
        # what reads a bucket's cells from the window (the window may have grown since)
        return tuple(bucket[:5] + (itemgetter(*[offset - low for offset in bucket[7]]),
                                   bucket[6], bucket[7]) for bucket in buckets)


def _split(flat: int, width: int) -> tuple[int, int]:
    dr, dc = divmod(flat, width)
    if dc > width // 2:
        dr, dc = dr + 1, dc - width
    return dr, dc


def _layout(conditions: tuple[tuple[int, int], ...], anchor: int, width: int) -> tuple:
    """How a rule's cells lie around the precondition at offset ``anchor``: the columns it
    reads in the anchor's row and the rows in its column, each as ``(lowest, highest)`` with
    the anchor's own, and the offsets of the other cells."""
    cols, rows, others = [0], [0], []
    for delta, _ in conditions:
        relative = delta - anchor
        dr, dc = _split(relative, width)
        if dr == 0:
            cols.append(dc)
        elif dc == 0:
            rows.append(dr)
        else:
            others.append(relative)
    return min(cols), max(cols), min(rows), max(rows), tuple(others)


def signature(rules: list[tuple[Rule, float]], codes: dict[str, int], focus_codes: frozenset,
              objective, self_code, world_curiosity: bool, encounter_curiosity: bool,
              doubtful: Optional[dict[Rule, float]] = None,
              walked_into: Optional[frozenset] = None) -> tuple:
    """What a predictor's predictions depend on: ``(rule set, order of expectations)``, where
    the rule set also holds the glyphs known, the focus values, the objective, the rules in
    doubt and the values the agent has walked into (where they count). Expectations matter
    only through their order, which breaks ties between rules."""
    ranks = {value: rank for rank, value in enumerate(sorted({e for _, e in rules}))}
    doubts = tuple(sorted(doubtful.items())) if doubtful else ()
    return ((tuple(rule for rule, _ in rules), len(codes), focus_codes, objective, self_code,
             world_curiosity, encounter_curiosity, doubts, walked_into),
            tuple(ranks[e] for _, e in rules))


class Prediction:
    """A predicted state, as the planner carries it."""

    __slots__ = ("cells", "anchors", "inventory", "certainty", "reward", "objective", "best",
                 "changed", "desired", "avoided", "plain", "key", "allowed")

    def __init__(self, cells, anchors, inventory, certainty, reward, objective, best=None,
                 changed=()):
        self.cells: bytes = cells
        self.anchors: tuple[int, ...] = anchors
        self.inventory: tuple[int, ...] = inventory
        self.certainty: float = certainty
        self.reward: float = reward
        self.objective: bool = objective
        self.best: Optional[dict[int, tuple]] = best
        """The predictor's choice at each predicted cell: ``(rank, rule, say, value)``, ``say``
        the certainty it gives the prediction (None: none, see :func:`_score_around`),
        ``value`` the rule's result there."""
        self.changed: list[int] = changed
        """The cells whose value the prediction changes."""
        self.desired: bool = certainty >= 1.0 and (reward > 0 or bool(objective))
        """A certain gain, or the level's objective reached for certain."""
        self.avoided: bool = reward < 0
        """A loss is foreseen: not planned through, nor tried out of curiosity, even when the
        rule that foresees it matches only in part."""
        self.plain: bool = certainty >= 1.0 and not self.desired and not self.avoided
        """Certain, and neither a gain nor a loss: a state to plan on from."""
        self.key: tuple = (cells, inventory)
        """What tells states apart in a search: the map and the inventory."""
        self.allowed: Optional[tuple] = None
        """Caution's verdict on the step to this state, kept by caution with what it rests
        on (``Caution.allows``)."""

    @property
    def applied(self) -> Optional[dict[int, tuple[CompiledRule, float]]]:
        """The rule used at each predicted cell, and how well it matched; None for the
        present state, which no rule predicted."""
        if self.best is None:
            return None
        return {cell: (compiled, rank[0]) for cell, (rank, compiled, *_) in self.best.items()}


class Partition:
    """The rules of one action and load as a predictor uses them: compiled, and grouped by
    the value each is anchored on. What it predicts depends only on ``basis``, so a
    predictor whose rules of that action and load rest on the same basis takes it over from
    the one before, groups, memos and all."""

    def __init__(self, basis: tuple) -> None:
        self.basis = basis
        """The setting the rules were compiled under, and each rule with its expectation and
        doubt, in their order."""
        self.groups: dict[int, AnchorGroup] = {}
        self.compiled: list[CompiledRule] = []
        self.first: Optional[int] = None
        """The place among the members of the first rule that compiled (None: none did)."""
        self.moves = False
        """Whether some rule foresees the world change a cell by itself."""
        self.gains = False
        """Whether some rule foresees a reward."""


class Predictor:
    """Predicts with a fixed set of rules; build a new one whenever the rules change."""

    def __init__(self, rules: list[tuple[Rule, float]], codes: dict[str, int],
                 padded_width: int, focus_codes: Iterable[int],
                 objective: Optional[tuple[int, int, int]] = None,
                 where: Optional[Callable] = None, self_code: Optional[int] = None,
                 world_curiosity: bool = False, encounter_curiosity: bool = False,
                 made_of: Optional[tuple] = None,
                 doubtful: Optional[dict[Rule, float]] = None,
                 agent_persists: bool = False,
                 compiled_parts: Optional[dict] = None,
                 encounters_in_the_way: bool = False,
                 walked_into: Optional[frozenset] = None,
                 stays_unless_placed: bool = False,
                 borrowed_loads: bool = False,
                 previous: Optional["Predictor"] = None,
                 places: Optional[list[int]] = None) -> None:
        """``doubtful`` maps rules to the most certain a prediction by them can be (see
        ``CompiledRule.doubt``). ``compiled_parts``: what :meth:`_compile` worked out for
        each rule before, to be kept and used again by the predictors that follow, for one
        map width and one agent's code (the codes of glyphs never change). ``walked_into``,
        with ``agent_persists``: the values the agent has moved toward; a rule that would put
        the agent into another cell, failing there only on values it has never moved toward,
        counts as one failing on a cell not seen yet (None: only on cells not seen yet).
        ``stays_unless_placed``, with ``agent_persists``: a step that foresees the agent
        nowhere, where no such rule would put it anywhere, foresees it where it was.
        ``previous``: the predictor this one follows, for the same map width and agent's
        code; the rules of each action and load that are as they were there, in the same
        order, weights and doubts, are not compiled again but taken over with what their
        groups have worked out (:class:`Partition`): a step changes the weights of one
        action's rules, and seldom more. ``places``: an increasing number for each rule, to
        break ties by (``CompiledRule.order``; by default its place in ``rules``): numbered
        by where they stand among all the agent's rules (``Knowledge.places``), a rule keeps
        its number while others come and go, and its compiled form with it."""
        self.width = padded_width
        self.self_code = self_code
        self.focus_codes = frozenset(focus_codes)
        self.objective = objective
        self.world_curiosity = world_curiosity
        self.groups: dict[tuple[str, tuple[int, ...]], dict[int, AnchorGroup]] = {}
        self.can_gain = objective is not None
        """Whether some prediction could be a gain: the level has an objective, or some rule
        foresees a reward."""
        self.world_moves = False
        """Whether some rule foresees the world change a cell by itself: a rule not about the
        agent that does more than keep a cell as it is (a cat walking, a ball rolling)."""
        self._compiled: list[CompiledRule] = []
        self._makers: Optional[list[tuple[frozenset, int, bool]]] = None
        """For each rule, once :meth:`gain_possible` is first asked: the values it reads, the
        value it brings about and whether it foresees a reward."""
        self.persistent_code = self_code if agent_persists else None
        """With ``agent_persists``: the agent's code. A prediction that loses it, where a rule
        would have put it into a cell not seen yet, is no more certain than that rule."""
        self.walked_into = walked_into if agent_persists else None
        """With ``agent_persists``, where given: the values the agent has moved toward."""
        self.encounter_code = self_code if encounter_curiosity else None
        """With encounter curiosity: a rule not about the agent still counts toward the
        certainty where the agent stands on one of the cells it reads."""
        self.in_the_way = encounters_in_the_way and encounter_curiosity
        """With ``encounters_in_the_way``: an encounter counts even where another rule
        anchored on the same object matches in full (the ball's cell empties for certain)."""
        # what a load's groups, and what they work out, rest on beside its own rules
        setting = (len(codes), self.focus_codes, self_code, padded_width, world_curiosity,
                   self.persistent_code, self.encounter_code, self.in_the_way,
                   self.walked_into)
        loads: dict[tuple[str, tuple[int, ...]], list[tuple[int, Rule, float]]] = {}
        for order, (rule, expectation) in enumerate(rules):
            loads.setdefault((rule.action, rule.inventory), []).append(
                (order if places is None else places[order], rule, expectation))
        earlier = previous.partitions if previous is not None else {}
        self.partitions: dict[tuple[str, tuple[int, ...]], Partition] = {}
        """The rules of each action and load, compiled and grouped (:class:`Partition`)."""
        placed = []
        for load, members in loads.items():
            basis = (setting, tuple((rule, expectation, doubtful.get(rule) if doubtful else None)
                                    for _, rule, expectation in members))
            part = earlier.get(load)
            if part is None or part.basis != basis:
                part = self._partition(basis, members, codes, where, doubtful, compiled_parts,
                                       part)
            self.partitions[load] = part
            if part.first is not None:  # in the order of the first rule of each that compiles
                placed.append((members[part.first][0], load, part))
        placed.sort(key=lambda entry: entry[0])
        for _, load, part in placed:
            self.groups[load] = part.groups
            self._compiled.extend(part.compiled)
            self.world_moves = self.world_moves or part.moves
            self.can_gain = self.can_gain or part.gains
        self.signature = made_of if made_of is not None else signature(
            rules, codes, self.focus_codes, objective, self_code, world_curiosity,
            encounter_curiosity, doubtful)
        """All the predictions rest on (:func:`signature`): two predictors of one signature
        predict the same."""
        self.positional = any(rule.where is not None for rule, _ in rules)
        self.stays_unless_placed = stays_unless_placed and agent_persists
        """Whether a prediction that loses the agent, where no rule would put it into a cell
        untried, keeps it where it was (the rules still say how sure of the step they are)."""
        self.borrowed_loads = borrowed_loads
        """Whether an action with no rule under what the agent carries is foreseen, unsure, by
        its rules under the load it has the most rules for (:meth:`_donor`)."""
        self._donors: dict[str, Optional[dict]] = {}
        self.cache: dict = {}
        """What each group's rules work out around an anchor, by the cells they read there
        (:func:`_score_around`). Not taken over from ``previous``: a cache kept from
        predictor to predictor grows to its limit, and lookups in it came out slower than
        working the contributions out again (food-with-cat 128 to 112 steps/s)."""
        self.memo: dict[tuple, dict[str, Optional[Prediction]]] = {}
        self.remember = False
        """Whether to keep predictions to look up; worth it only for a predictor used again."""
        self._settings = (self.groups, self.cache, self.positional, self.encounter_code,
                          self.persistent_code, self.in_the_way, self.walked_into,
                          self.focus_codes, self.stays_unless_placed, self.objective)
        """What every prediction reads of the predictor, read at once (none of it changes)."""

    def _compile(self, rule: Rule, order: int, expectation: float, codes: dict[str, int],
                 where, doubtful: Optional[dict[Rule, float]],
                 kept: Optional[dict]) -> Optional[CompiledRule]:
        parts = None if kept is None else kept.get(rule)
        if parts is None:
            if rule.result not in codes or any(v not in codes for _, _, v in rule.conditions):
                return None  # a glyph this map has never shown cannot match
            conditions = tuple((dr * self.width + dc, codes[v]) for dr, dc, v in rule.conditions)
            at = None if rule.where is None or where is None else where(rule.where)
            result = codes[rule.result]
            inert = (result != self.self_code and (0, result) in conditions
                     and rule.reward == 0 and rule.inventory_after == rule.inventory)
            reach = tuple(abs(dr) + abs(dc) for dr, dc, _ in rule.conditions)
            # a rule about the agent is attended where the agent is; others where their
            # focus objects are, and only where their own cell holds what they need: the
            # agent can try what it is unsure of, but a cat far from the food says nothing
            # about what happens when a cat walks into food
            about_self = any(code == self.self_code for _, code in conditions)
            own = None if about_self else \
                next((code for delta, code in conditions if delta == 0), None)
            feeders = () if about_self else tuple(
                (delta, code) for delta, code in conditions if delta != 0 and code == result)
            layouts = {delta: _layout(conditions, delta, self.width) for delta, _ in conditions}
            parts = [(conditions, result, at, reach, inert, about_self, own, feeders, layouts),
                     None]
            if kept is not None:
                kept[rule] = parts
        (conditions, result, at, reach, inert, about_self, own, feeders, layouts), last = parts
        # that some other cell stays as it is (the wall behind the agent) is nothing to
        # check: it is seldom in view when it could be seen to come true
        doubt = doubtful[rule] if doubtful and not inert and rule in doubtful else 1.0
        sources = tuple(feeder for feeder in feeders if feeder[1] in self.focus_codes) \
            if feeders else ()
        if last is not None and last.order == order and last.expectation == expectation \
                and last.doubt == doubt and last.sources == sources:
            return last  # as the predictor before compiled it
        parts[1] = CompiledRule(rule, order, conditions, result, expectation, at, reach, own,
                                sources, doubt, inert, about_self, layouts)
        return parts[1]

    def _partition(self, basis: tuple, members: list[tuple[int, Rule, float]],
                   codes: dict[str, int], where, doubtful: Optional[dict[Rule, float]],
                   kept: Optional[dict], previous: Optional["Partition"]) -> "Partition":
        """The rules of one action and load (``members``: each with its place among all the
        rules, and its expectation), compiled and grouped by the value they are anchored on;
        where ``previous`` (the same load's in the predictor before) was made under the same
        setting, each group takes over the buckets of its group there that are as they were
        (:meth:`AnchorGroup.freeze`)."""
        part = Partition(basis)
        by_code = part.groups
        self_code, focus_codes, width = self.self_code, self.focus_codes, self.width
        for index, (order, rule, expectation) in enumerate(members):
            compiled = self._compile(rule, order, expectation, codes, where, doubtful, kept)
            if compiled is None:
                continue
            if part.first is None:
                part.first = index
            part.compiled.append(compiled)
            if not compiled.about_self and not compiled.inert:
                part.moves = True
            if rule.reward > 0:
                part.gains = True
            about_self = compiled.about_self
            for delta, code in compiled.conditions:
                if code == self_code if about_self else code in focus_codes:
                    group = by_code.get(code)
                    if group is None:
                        # unless asked to, the agent is not curious about what it cannot
                        # bring about: a cat's uncertain turn is watched, not planned for
                        group = by_code[code] = AnchorGroup(
                            width, counts=self.world_curiosity or code == self_code)
                    group.add(delta, compiled)
        earlier = None if previous is None or previous.basis[0] != basis[0] else \
            previous.groups
        for code, group in by_code.items():
            group.freeze(earlier.get(code) if earlier is not None else None)
        return part

    def gain_possible(self, cells: bytes) -> bool:
        """Whether the rules could bring about a gain from ``cells`` at all: whether some
        rule that foresees a reward, or the objective, reads only values that the map holds
        or that rules reading only such values bring about (what is carried is not
        considered). A gain is foreseen for certain only where its rule matches in full, so
        where none can, a search of any depth finds none: food out of view, say."""
        if not self.can_gain:
            return False
        makers = self._makers
        if makers is None:
            makers = self._makers = [
                (frozenset(code for _, code in compiled.conditions), compiled.result,
                 compiled.rule.reward > 0) for compiled in self._compiled]
        held = set(cells)
        grew = True
        while grew:
            grew = False
            for reads, result, _ in makers:
                if result not in held and reads <= held:
                    held.add(result)
                    grew = True
        if self.objective is not None and self.objective[0] in held and \
                self.objective[1] in held:
            return True
        return any(gains and reads <= held for reads, _, gains in makers)

    def knows(self, action: str, inventory: tuple[int, ...]) -> bool:
        """Whether some rule says what this action does to the agent or next to it."""
        return self.self_code in self.groups.get((action, inventory), {})

    def predict(self, cells: bytes, anchors: tuple[int, ...], inventory: tuple[int, ...],
                action: str, explain: bool = False, keep: bool = True) -> Optional[Prediction]:
        """The state after ``action``; None when the rules foresee no change at all.

        Every prediction says which rule it used at each cell (``applied``); ``explain`` is
        kept for callers that ask for it by name. Once the predictor serves a second step
        (``remember``), each prediction is made once and then looked up: the searches of
        step after step under the same rules ask for many of the same. ``keep=False``: not
        looked up nor remembered (a made-up state that no search will reach)."""
        if not self.remember or not keep:
            return self.predict_anew(cells, anchors, inventory, action)
        row = self.row(cells, anchors, inventory)
        known = row.get(action, MISSING)
        if known is MISSING:
            known = row[action] = self.predict_anew(cells, anchors, inventory, action)
        return known

    def row(self, cells: bytes, anchors: tuple[int, ...],
            inventory: tuple[int, ...]) -> dict[str, Optional[Prediction]]:
        """The predictions remembered from one state, by action (``remember`` on): the
        search looks them up here, one state at a time."""
        memo = self.memo
        key = (cells, anchors, inventory)
        found = memo.get(key)
        if found is None:
            if len(memo) >= MEMO_LIMIT:
                memo.clear()
            found = memo[key] = {}
        return found

    def foresees_nothing(self, cells: bytes, anchors: tuple[int, ...],
                         inventory: tuple[int, ...], action: str) -> bool:
        """Whether the rules foresee for certain that ``action`` changes nothing: some rule
        applies, every one in full, and none changes a cell or the values. (``predict`` gives
        None for this and for no rule applying at all.)"""
        return self.predict_anew(cells, anchors, inventory, action, still=True) is STILL

    def predict_anew(self, cells: bytes, anchors: tuple[int, ...], inventory: tuple[int, ...],
                     action: str, still: bool = False) -> Optional[Prediction]:
        """``predict``, made afresh: neither looked up nor remembered (the search keeps a
        state's row of remembered predictions itself, :meth:`row`)."""
        groups, cache, positional, encounter_code, persistent, in_the_way, walked_into, \
            focus, stays, objective = self._settings
        by_code = groups.get((action, inventory))
        borrowed = False
        if not by_code:
            by_code = self._donor(action) if self.borrowed_loads else None
            if not by_code:
                return None
            borrowed = True
        group_of = by_code.get
        look_up = cache.get
        best: dict[int, tuple] = {}
        claim = None  # the best-ranked rule that foresees the values change
        arriving = None  # how well the best rule that puts the agent somewhere matched
        for q in anchors:
            group = group_of(cells[q])
            if group is None:
                continue
            a, b, c, d, w, others = group.footprint
            key = (group, cells[q + a:q + b], cells[q + c:q + d:w],  # the footprint
                   tuple([cells[q + o] for o in others]) if others else None,
                   q if positional else 0)
            found = look_up(key)
            if found is None:
                found = cache[key] = _score_around(cells, q, group, encounter_code,
                                                   persistent, in_the_way, walked_into)
                if len(cache) > CACHE_LIMIT:
                    cache.clear()
            entries, anchor_claim, arrival = found
            if arrival is not None and (arriving is None or arrival > arriving):
                arriving = arrival
            if best:
                for relative, chosen in entries:
                    cell = q + relative
                    held = best.get(cell)
                    if held is None or chosen[0] > held[0]:
                        best[cell] = chosen
            else:  # the first anchor with rules: nothing to compare with yet
                for relative, chosen in entries:
                    best[q + relative] = chosen
            if anchor_claim is not None and (claim is None or anchor_claim[0] > claim[0]):
                claim = anchor_claim
        if not best:
            return None
        new = bytearray(cells)
        changed = []
        certainty = 1.0
        if borrowed:  # what another load's rules say of the values is not said of this one
            certainty, claim = BORROWED_CERTAINTY, None
        for cell, chosen in best.items():
            say = chosen[2]
            if say is not None and say < certainty:
                certainty = say
            result = chosen[3]
            if new[cell] != result:
                new[cell] = result
                changed.append(cell)
        if not changed and claim is None and certainty >= 1.0:
            return STILL if still else None
        # ``arriving`` is set only at the agent's cell (``persistent``)
        if arriving is None and stays and \
                all(new[c] != persistent for c in changed):  # no changed cell gets the agent
            home = next((q for q in anchors if cells[q] == persistent), None)
            if home is not None and new[home] not in focus:
                # foreseen out of its cell and into none, where no rule would put it into
                # a cell untried: the rule for leaving was too general (beside a wall)
                new[home] = persistent
                changed.remove(home)
                if not changed and claim is None and certainty >= 1.0:
                    return STILL if still else None
        # the focus cells after the step, in the order of those before it and then of the
        # changes: only a changed cell can come to hold a focus value or stop holding one
        moved = list(anchors)
        for c in changed:
            if c in anchors:
                if new[c] not in focus:
                    moved.remove(c)
            elif new[c] in focus:
                moved.append(c)
        if arriving is not None and changed and arriving < certainty and \
                all(new[m] != persistent for m in (moved if persistent in focus
                                                   else (*changed, *anchors))):
            # the agent is always somewhere: a step that foresees it leaving its cell but
            # arriving nowhere, where a rule would put it into a cell not seen yet, is only
            # as certain as that rule (where the agent is a focus value, ``moved`` holds
            # every cell it could be in)
            certainty = arriving
        # what happens to the values is a matter of the whole step, not of one cell: a rule
        # that foresees a reward counts even where another rule wins its cell
        reward, inventory_after = (0, inventory) if claim is None else \
            (claim[1].reward, claim[1].inventory_after)
        objective = objective is not None and bool(changed) and \
            self._objective_met(new, changed)
        return Prediction(bytes(new), tuple(moved), inventory_after, certainty, reward,
                          objective, best, changed)

    def _donor(self, action: str) -> Optional[dict]:
        """With ``borrowed_loads``: the rules of ``action`` under the load it has the most
        rules for, to foresee it under a load it has none for (a key of a colour never
        carried before); None where it has rules under no load. The same for every load
        without rules, so kept by action."""
        if action not in self._donors:
            loads = [(sum(len(group.entries) for group in by_code.values()), by_code)
                     for (other, _), by_code in self.groups.items() if other == action]
            self._donors[action] = max(loads, key=lambda load: load[0])[1] if loads else None
        return self._donors[action]

    def _objective_met(self, cells: bytearray, changed: list[int]) -> bool:
        """Whether a changed cell completes the objective (the predictor has one)."""
        first, second, offset = self.objective
        for cell in changed:
            if cells[cell] == first and cells[cell + offset] == second:
                return True
            if cells[cell] == second and cells[cell - offset] == first:
                return True
        return False


def _in_the_way(cells: bytes, cell: int, compiled: CompiledRule, agent: int) -> bool:
    """Whether the agent stands on the rule's own cell and the rule fails only where it
    stands: it would bring its object into the agent's cell but for the agent."""
    return cells[cell] == agent and all(cells[cell + delta] in (code, agent)
                                        for delta, code in compiled.conditions)


def _untried(value: int, code: int, walked_into: Optional[frozenset]) -> bool:
    """Whether a precondition on ``code`` holds at a cell of ``value``, or fails only for
    want of trying: the cell has not been seen, or (``walked_into`` given) holds a value the
    agent has never moved toward."""
    return value == code or value == UNKNOWN or (
        walked_into is not None and value not in walked_into)


def _score_around(cells: bytes, q: int, group: AnchorGroup,
                  encounter_code: Optional[int] = None,
                  persistent_code: Optional[int] = None, in_the_way: bool = False,
                  walked_into: Optional[frozenset] = None) -> tuple:
    """The rules anchored at ``q`` that reach the best score there: ``(relative cell, (rank,
    rule, say, result))`` for the best rule of each cell they predict, and the best of them that
    foresees the values change, if any. ``say`` is the certainty the rule gives the prediction
    (its score, at most its ``doubt``), or None where it has no say: it has one where its
    group counts toward the certainty, or in an encounter, where the rule fails to match only
    where ``encounter_code`` (the agent) stands: it would hold but for the agent. Third, where
    ``persistent_code`` (the agent) is at ``q``: the best score of a rule that puts it into
    another cell and fails only on cells not seen yet, or on values not in ``walked_into``
    where that is given (None: no such rule). With
    ``in_the_way``, an encounter is kept below the best score too: a ball's cell emptying for
    certain does not make certain where it goes, when the rule that brings it into the next
    cell fails only for the agent standing there."""
    agent = persistent_code if persistent_code is not None and \
        cells[q] == persistent_code else None
    if group.buckets is None:
        best, arrival = _screened(cells, q, group.unpacked, agent, encounter_code, in_the_way,
                                  walked_into)
    else:
        best, arrival = _bucketed(cells, q, group.buckets, group.window, agent,
                                  encounter_code, in_the_way, walked_into)
    if not best:
        return (), None, None
    # a rule that only keeps some other cell as it is does not set the bar: that the wall
    # behind the agent stays a wall says nothing about the cell it steps into
    top = None
    for rank, compiled in best.values():
        if not compiled.inert and (top is None or rank[0] > top):
            top = rank[0]
    if top is None:
        top = max(rank[0] for rank, _ in best.values())
    counts = group.counts
    entries = []
    claim = None
    for relative, (rank, compiled) in best.items():
        cell = q + relative
        share = rank[0]
        if share < top and not (  # only a rule that keeps its cell can be above it ...
                in_the_way and _in_the_way(cells, cell, compiled, encounter_code)):
            continue  # ... but for one that the agent alone keeps from bringing the object in
        encounter = False
        if share < 1.0:
            if encounter_code is not None and not counts:  # failing only for the agent
                encounter = True
                for delta, code in compiled.conditions:
                    value = cells[cell + delta]
                    if value != code and value != encounter_code:
                        encounter = False
                        break
            if not counts and _wanting(cells, cell, compiled.sources):
                # a rule only watched, matching in part, foresees nothing where what it
                # would bring in is not there to come: a rule learned beside the cat,
                # matched in part at the cup, must not foresee a cat walking in out of the
                # floor, nor out of the agent standing where the cat would come from
                continue
        say = (share if share < compiled.doubt else compiled.doubt) \
            if counts or encounter else None
        entries.append((relative, (rank, compiled, say, compiled.result)))
        if compiled.changes_values and (claim is None or rank > claim[0]):
            claim = (rank, compiled.rule)
    return tuple(entries), claim, arrival


def _wanting(cells: bytes, cell: int, sources: tuple[tuple[int, int], ...]) -> bool:
    """Whether some cell a rule would bring its object in from (``sources``) lacks it."""
    for delta, code in sources:
        if cells[cell + delta] != code:
            return True
    return False


def _screened(cells: bytes, q: int, unpacked: tuple, agent: Optional[int],
              encounter_code: Optional[int], in_the_way: bool,
              walked_into: Optional[frozenset]) -> tuple[dict[int, tuple], Optional[float]]:
    """For :func:`_score_around`: the best ``(rank, rule)`` of each cell the rules of
    ``unpacked`` predict around ``q``, each rule screened as it comes (where it holds, what
    its own cell must hold), in the order of ``unpacked``; and the best score of a rule that
    puts ``agent`` into another cell, failing only where untried (None: none)."""
    best: dict[int, tuple] = {}
    arrival = None
    for anchor, relative, compiled, where, own, ceiling, checks, result, size in unpacked:
        cell = q - anchor
        if where is not None and where != cell:
            continue
        if own is not None and cells[cell] != own and not (
                in_the_way and cells[cell] == encounter_code and
                _in_the_way(cells, cell, compiled, encounter_code)):
            continue
        held = best.get(relative)
        arriving = agent is not None and anchor != 0 and result == agent
        if held is not None and not arriving and held[0] > ceiling:
            continue  # held by a rule ranked above the best this one can be
        matched = 0
        far = 0
        for delta, code, reach in checks:
            if cells[cell + delta] == code:
                matched += 1
            else:
                far += reach
        share = matched / size
        if arriving and (arrival is None or share > arrival) and all(
                _untried(cells[cell + delta], code, walked_into)
                for delta, code, _ in checks):
            arrival = share  # it fails only where the agent has not seen, or not tried
        if held is not None and share < held[0][0]:
            continue  # ranks compare by the share first: it cannot win the cell
        rank = (share, size, far, compiled.expectation, -compiled.order)
        if held is None or rank > held[0]:
            best[relative] = (rank, compiled)
    return best, arrival


def _bucketed(cells: bytes, q: int, buckets: tuple, window: tuple[int, int],
              agent: Optional[int],
              encounter_code: Optional[int], in_the_way: bool,
              walked_into: Optional[frozenset]) -> tuple[dict[int, tuple], Optional[float]]:
    """:func:`_screened`, bucket by bucket (:attr:`AnchorGroup.buckets`), each bucket's
    choice looked up under the cells it reads where it was made before. The cells come in
    the order ``_screened`` gives them: that of the first rule let in for each."""
    found = []
    arrival = None
    low, high = window
    around = cells[q + low:q + high]
    for bucket in buckets:
        footprint, known = bucket[5], bucket[6]
        key = footprint(around)
        choice = known.get(key)
        if choice is None:
            if len(known) >= MEMO_LIMIT:
                known.clear()
            choice = known[key] = _bucket_choice(cells, q, bucket, agent, encounter_code,
                                                 in_the_way, walked_into)
        first, relative, held, arrived = choice
        if arrived is not None and (arrival is None or arrived > arrival):
            arrival = arrived
        if held is not None:
            found.append((first, relative, held))
    if len(found) > 1:
        found.sort()
    return {relative: held for _, relative, held in found}, arrival


def _bucket_choice(cells: bytes, q: int, bucket: tuple, agent: Optional[int],
                   encounter_code: Optional[int], in_the_way: bool,
                   walked_into: Optional[frozenset]) -> tuple:
    """One bucket's part of :func:`_bucketed`: ``(first, relative, (rank, rule), arrival)``,
    the rules its cell's value lets in matched best first by :func:`_screened`, so that a
    rule ranked below one that matched in full is passed over unmatched; ``(rank, rule)``
    None where none is let in, ``first`` the place of the first of them."""
    anchor, relative, plain, by_own, screened = bucket[:5]
    cell = q - anchor
    value = cells[cell]
    first = None
    if in_the_way and value == encounter_code:  # the agent on the cell: rule by rule
        indices, entries = screened
    else:
        ranked = by_own.get(value, plain)
        if ranked is None:
            return None, relative, None, None
        first, entries = ranked  # best first: a rule ranked below a full match goes unmatched
    chosen, arrived = _screened(cells, q, entries, agent, encounter_code, in_the_way,
                                walked_into)
    held = chosen.get(relative)
    if held is not None and first is None:  # the first rule that the screening let in
        first = next(index for index, (_, _, compiled, _, own, *_) in zip(indices, entries)
                     if own is None or own == value or
                     _in_the_way(cells, cell, compiled, encounter_code))
    return first, relative, held, arrived
