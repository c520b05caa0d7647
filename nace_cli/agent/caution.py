"""Caution: an experiment is not worth an object that can never be brought back.

A curious agent that pushes a ball against a wall to see what the wall does to it has lost
the ball for good: nothing can stand between the wall and the ball to push it back. The
paper's agent has no notion of that. Here the planner asks the agent's own rules, of every
certain step that moves an object, whether it could be undone: whether moves the rules
foresee, each the agent stepping into the object from a cell where it could stand (a ball
pushed on, a cup swapped back), bring the object back where it was, straight back or round
a corner. The search goes on from no state such a
step leads to. A step that brings a gain is not asked (the gain is what the object is for),
nor is the last, unsure step of a curious plan: it is the experiment itself, and what it
does is not known, so neither is whether it can be undone.

The first push of a box is such an experiment: before it, no rule says that boxes move,
so none can say whether a push could be undone. With ``wary_experiments``, where the
experiment chosen walks into something not met yet, with room beyond it and nothing the
agent can stand on past that, the planner makes the same contact from another side where
there is one (:meth:`Caution.contact`). With ``wary_pushes``, a push of something already
seen to change (a box that went onto its target, never seen pushed) is such an experiment
too, on what that action does to its kind; and where no way of making a risky experiment
loses nothing, another experiment is made first.

Everything it uses is learned: which cells the agent can stand on (values it has stepped
onto), what it leaves behind when it moves (the floor), how far each action moves it, and what
each action does (its rules). An object is any value the agent's rules move one cell but the
agent and the floor: one ball of several, never alone in view, as much as the only one. What
it does not check: that the agent can reach the cell it would push from, and changes that are
not moves (a key spent in a door is gone, and so is the way to the other door).
"""

from __future__ import annotations

from collections import deque
from typing import Iterable, Iterator, Optional

from nace_cli.agent.hypothesizer import DIRECTION
from nace_cli.agent.predictor import Prediction, Predictor
from nace_cli.agent.state import UNKNOWN

UNDO_POSITIONS = 24
"""Most cells of the object's way back one check looks at."""
GAIN_POSITIONS = 64
"""Most cells of an object's way to a gain one check looks at (:meth:`Caution.strands`)."""
VERDICT_LIMIT = 200_000
"""Most verdicts kept to look up; past it, they start over."""
PUSH_LIMIT = 2_000
"""Most maps whose pushes are kept to look up; past it, they start over."""


class Verdicts:
    """What cautions of one predictor and one basis (:meth:`Caution.verdict_basis`) work
    out and share: whether a move can be undone, by state, and where each push the undo
    checks try takes the object, by the map it is tried on."""

    def __init__(self) -> None:
        self.undoable: dict[tuple, bool] = {}
        self.pushes: dict[tuple, dict[tuple[int, str], tuple[int, bool]]] = {}
        """For a map without the agent and the object (with the other objects' cells and
        the inventory, and the object's value): for each cell the object is at and action
        that pushes it from there, the cell the rules move it to for certain (-1: none), and
        whether the push is a certain gain."""


class Caution:
    """Tells the planner whether a step can be undone, by the agent's own rules; made once
    per decision, with what the agent has learned of where it can stand and how it moves."""

    def __init__(self, predictor: Predictor, moves: dict[str, tuple[int, int]],
                 stand_on: Iterable[int], floor: int, met: Iterable[int] = (),
                 inside: Optional[bytes] = None,
                 verdicts: Optional[Verdicts] = None,
                 changing: Iterable[int] = (), seen_changing: Iterable[int] = (),
                 shared_targets: bool = False) -> None:
        """``verdicts``, where given, are those of an earlier caution with the same predictor,
        moves, cells to stand on and floor (:meth:`verdict_basis`): kept, they spare it
        the checks the searches of earlier steps made. ``shared_targets``: see
        :meth:`strands`."""
        self.predictor = predictor
        width = predictor.width
        self.moves = tuple((action, dr * width + dc) for action, (dr, dc) in moves.items())
        """Each action that moves the agent, with the flat step it moves it by."""
        self.steps = dict(self.moves)
        self.stand_on = frozenset(stand_on)
        self.floor = floor
        self.not_objects = frozenset((UNKNOWN, predictor.self_code, floor))
        """What never counts as an object: the agent and the floor. Any other value a rule
        about the agent moves one cell does, not only the focus values (values once alone in
        the map): balls seen two at a time from the first view never are."""
        self.untouched = frozenset(range(256)) - frozenset(met) - self.not_objects - \
            self.stand_on
        """Values the agent has never walked into nor stood on, and never seen to change:
        what a first push would be the first news of (a box; not a ball that rolls by
        itself, nor a wall once bumped into)."""
        self.changing = frozenset(changing) - self.not_objects
        """Values seen to change (a box pushed, a ball rolling): with ``wary_pushes``, an
        unsure step into one is an experiment that may push it where it is lost."""
        self.seen_changing = frozenset(seen_changing) - self.not_objects
        """Values seen to change, whatever ``changing`` holds: the kinds of object a gain
        can leave with no gain in reach (:meth:`strands`)."""
        self.shared_targets = shared_targets
        self.inside = inside
        """Which flat cells lie inside the map (1) rather than in its padding (0); none
        given: all of them."""
        self.memory = Verdicts() if verdicts is None else verdicts
        self.verdicts = self.memory.undoable
        self.refused = 0
        """Steps refused so far: whether a search without caution could find more."""

    @staticmethod
    def verdict_basis(moves: dict[str, tuple[int, int]], stand_on: Iterable[int],
                      floor: int) -> tuple:
        """All a verdict of :meth:`_undoable` rests on beside the predictor and the state:
        cautions of one predictor and one basis can share their verdicts."""
        return tuple(moves.items()), frozenset(stand_on), floor

    def allows(self, before: Prediction, after: Prediction, action: str) -> bool:
        """False when the step from ``before`` to ``after`` moves an object one cell, by a
        rule about the agent, to where the agent's rules cannot bring it back.

        A prediction is made from one state (the predictor remembers it by that state), so
        the verdict is kept on it, beside the verdicts of :meth:`_undoable`, which hold
        exactly while the predictor and the basis do."""
        kept = after.allowed
        if kept is not None and kept[0] is self.verdicts:
            if not kept[1]:
                self.refused += 1
            return kept[1]
        verdict = self._allows(before, after)
        after.allowed = (self.verdicts, verdict)
        return verdict

    def _allows(self, before: Prediction, after: Prediction) -> bool:
        old, new = before.cells, after.cells
        not_objects = self.not_objects
        width = self.predictor.width
        candidates = []
        for cell in after.changed:
            code = new[cell]
            if code not in not_objects:
                for step in (1, -1, width, -width):
                    origin = cell + step
                    if old[origin] == code and new[origin] != code:
                        candidates.append((origin, cell))
                        break
        if not candidates:
            return True
        chosen = after.best or {}  # which rule moved each cell
        for origin, target in candidates:
            compiled = chosen.get(target)
            if compiled is None or not compiled[1].about_self:
                continue  # the world's own doing (a cat walking), not the agent's
            if not self._undoable(after, origin, target):
                self.refused += 1
                return False
        return True

    def contact(self, before: Prediction, action: str) -> tuple[object, bool]:
        """What the unsure step ``action`` from ``before`` is an experiment on, and whether it
        is risky: were what stands in the cell it walks into pushed on a cell, it might not be
        pushed straight back, since the cell beyond it is floor or not seen yet (inside the
        map: a wall on the map's edge has nothing beyond it) and the one past that is nothing
        the agent can stand on (a wall, or a cell not seen yet) nor another of its kind.
        What the step does is not known, so caution cannot ask the rules whether it can be
        undone; it can only make the same experiment elsewhere.

        Walking into something ``untouched`` is a first contact, an experiment on that cell:
        made from another side, it is the same. Walking into something seen to change
        (``changing``) is an experiment on what this action does to its kind: made at another
        of them, or where this one has been moved to first, it is the same. (-1, False) for
        an action that moves the agent no known way, and for anything else walked into."""
        step = self.steps.get(action)
        if step is None:  # not seen to move yet: the way its name says (``EnvSpec.actions``)
            way = DIRECTION.get(action)
            if way is None:
                return -1, False
            step = way[0] * self.predictor.width + way[1]
        cells = before.cells
        me = self.predictor.self_code
        for at in before.anchors:
            if cells[at] == me:
                into = at + step
                code = cells[into]
                experiment: object = into
                if code in self.changing:
                    experiment = (code, action)
                elif code not in self.untouched:
                    return into, False
                beyond = into + step
                room = cells[beyond] == self.floor or (
                    cells[beyond] == UNKNOWN and (self.inside is None or self.inside[beyond]))
                past = cells[beyond + step]
                # another of the same kind past it would move as it does, were it pushed
                return experiment, room and past not in self.stand_on and past != code
        return -1, False

    def _undoable(self, state: Prediction, origin: int, target: int) -> bool:
        """Whether moves the agent's rules foresee for certain, each the agent stepping into
        the object from a cell it could stand on, bring the object from ``target`` back to
        ``origin`` (round corners too, within :data:`UNDO_POSITIONS` cells)."""
        with_object, others, code = self._bare(state, target)
        key = (with_object, origin, target, state.inventory)
        verdict = self.verdicts.get(key)
        if verdict is not None:
            return verdict
        verdict = any(to == origin for to, _, _ in self._ways(
            with_object, others, state.inventory, code, target, UNDO_POSITIONS))
        if len(self.verdicts) >= VERDICT_LIMIT:
            self.verdicts.clear()
        self.verdicts[key] = verdict
        return verdict

    def _bare(self, state: Prediction, cell: int) -> tuple[bytes, tuple[int, ...], int]:
        """The state's map without the agent (where it stands now is beside the point); the
        cells of the other objects than the one at ``cell`` among the state's focus cells;
        and that object's value."""
        me = self.predictor.self_code
        cells = bytearray(state.cells)
        others = tuple(a for a in state.anchors if cells[a] != me and a != cell)
        for a in state.anchors:
            if cells[a] == me:
                cells[a] = self.floor
        return bytes(cells), others, cells[cell]

    def _ways(self, with_object: bytes, others: tuple[int, ...], inventory: tuple[int, ...],
              code: int, cell: int, limit: int) -> Iterator[tuple[int, bool, int]]:
        """Breadth first from ``cell``, the pushes the agent's rules foresee for the object
        ``code`` there on ``with_object`` (a map without the agent), each the agent stepping
        into it from a cell it could stand on, while fewer than ``limit`` cells are reached:
        each push's :meth:`_push`, and the cell it pushes the object into. Where each push
        takes the object depends only on the map it is tried on without the object, so every
        check on one such map (another state of a search where only the agent and this
        object have moved) looks its pushes up."""
        floor_map = with_object[:cell] + bytes((self.floor,)) + with_object[cell + 1:]
        pushes = self._pushes(floor_map, others, inventory, code)
        reached = {cell}
        queue = deque([cell])
        while queue and len(reached) < limit:
            at = queue.popleft()
            for action, step in self.moves:
                stand = at - step  # the agent steps into the object from here
                if floor_map[stand] not in self.stand_on:
                    continue
                known = pushes.get((at, action))
                if known is None:
                    known = pushes[at, action] = self._push(floor_map, others, inventory,
                                                            code, at, stand, action)
                to = known[0]
                yield to, known[1], at + step
                if to >= 0 and to not in reached:
                    reached.add(to)
                    queue.append(to)

    def _pushes(self, floor_map: bytes, others: tuple[int, ...], inventory: tuple[int, ...],
                code: int) -> dict[tuple[int, str], tuple[int, bool]]:
        """The pushes worked out so far for the object ``code`` on ``floor_map`` (see
        :attr:`Verdicts.pushes`)."""
        by_map = self.memory.pushes
        pushes = by_map.get((floor_map, others, inventory, code))
        if pushes is None:
            if len(by_map) >= PUSH_LIMIT:
                by_map.clear()
            pushes = by_map[floor_map, others, inventory, code] = {}
        return pushes

    def _push(self, floor_map: bytes, others: tuple[int, ...], inventory: tuple[int, ...],
              code: int, at: int, stand: int, action: str) -> tuple[int, bool]:
        """Where the rules foresee for certain that ``action`` from ``stand`` moves the object
        ``code`` at ``at`` (pushed on, or swapped back to where the agent stood: a cup), on
        ``floor_map`` otherwise, -1 where they foresee no such move; and whether they foresee
        a certain gain."""
        predictor = self.predictor
        width = predictor.width
        there = bytearray(floor_map)
        there[at], there[stand] = code, predictor.self_code
        placed = tuple(a for a in others if a != stand) + (at, stand)
        back = predictor.predict(bytes(there), placed, inventory, action,
                                 keep=False)  # a made-up state: not worth keeping
        if back is None:
            return -1, False
        if back.certainty < 1.0 or back.cells[at] == code:
            return -1, back.desired
        return next((at + d for d in (1, -1, width, -width)
                     if back.cells[at + d] == code and there[at + d] != code), -1), \
            back.desired

    def strands(self, before: Prediction, after: Prediction) -> bool:
        """Whether the gain from ``before`` to ``after`` leaves another object of the kind
        it moves with no gain in reach that it had before: the step makes something new
        (a box placed on its target), and some other object of that kind could be pushed
        to a gain in ``before`` but not in ``after`` (:meth:`_gains`).

        With ``shared_targets``, also where the other objects of that kind, each pushed to a
        gain at a cell of its own, can make fewer gains in ``after`` than in ``before``: each
        of two boxes may still reach the one target left, but only one of them can be placed
        on it (:meth:`_gain_cells`, :func:`most_matched`)."""
        old, new = before.cells, after.cells
        not_objects = self.not_objects
        moved = {old[cell] for cell in after.changed
                 if old[cell] not in not_objects and old[cell] in self.seen_changing}
        if not moved or not any(new[cell] not in not_objects and new[cell] not in moved
                                for cell in after.changed):
            return False  # nothing moved that was seen to change, or nothing made
        touched = set(after.changed)
        for code in moved:
            others = []
            start = old.find(code)
            while start >= 0:
                if start not in touched and new[start] == code:
                    others.append(start)
                start = old.find(code, start + 1)
            if self.shared_targets and len(others) > 1:
                ahead = [self._gain_cells(before, cell) for cell in others]
                left = [self._gain_cells(after, cell) for cell in others]
                if any(had and not has for had, has in zip(ahead, left)) or \
                        most_matched(left) < most_matched(ahead):
                    return True
            elif any(self._gains(before, cell) and not self._gains(after, cell)
                     for cell in others):
                return True
        return False

    def _gains(self, state: Prediction, cell: int) -> bool:
        """Whether moves the agent's rules foresee for certain, each the agent stepping into
        the object at ``cell`` from a cell it could stand on, bring it to a push that is a
        certain gain (within :data:`GAIN_POSITIONS` cells of its way)."""
        with_object, others, code = self._bare(state, cell)
        return any(gain for _, gain, _ in self._ways(with_object, others, state.inventory,
                                                     code, cell, GAIN_POSITIONS))

    def _gain_cells(self, state: Prediction, cell: int) -> frozenset[int]:
        """The cells that pushes of the object at ``cell`` into them are certain gains, of
        the pushes :meth:`_gains` looks at (a box's targets within its reach)."""
        with_object, others, code = self._bare(state, cell)
        return frozenset(into for _, gain, into in self._ways(
            with_object, others, state.inventory, code, cell, GAIN_POSITIONS) if gain)


def most_matched(options: list[frozenset[int]]) -> int:
    """The most of the objects that can each be given a cell of its own from its
    ``options`` (a largest matching, by augmenting paths)."""
    owner: dict[int, int] = {}

    def place(taker: int, tried: set[int]) -> bool:
        for cell in options[taker]:
            if cell not in tried:
                tried.add(cell)
                if cell not in owner or place(owner[cell], tried):
                    owner[cell] = taker
                    return True
        return False
    return sum(place(taker, set()) for taker in range(len(options)))
