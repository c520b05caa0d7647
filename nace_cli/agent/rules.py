"""Rules ``(preconditions, action) => consequence`` and the evidence that weighs them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

Pos = tuple[int, int]
Condition = tuple[int, int, str]
"""``(drow, dcol, glyph)``: the cell at that offset from the consequence cell holds the glyph."""

MOVES = ("right", "down", "left", "up")
"""Movement actions in the order of a quarter turn clockwise (rows grow downwards)."""
AXIS = {"left": 0, "right": 0, "up": 1, "down": 1}
"""0: the action moves along a row, 1: along a column."""


def direction_word(action: str) -> Optional[str]:
    """The direction an action is named after: a move (``left``), or the end of ``VERB-left``
    (an action done facing that way, as putting something down to the left); None for an
    action named after no direction."""
    if action in AXIS:
        return action
    _, dash, word = action.rpartition("-")
    return word if dash and word in AXIS else None


def faces_a_way(action: str) -> bool:
    """Whether the action is done facing a direction without moving there (``drop-left``)."""
    return action not in AXIS and direction_word(action) is not None


def turned(action: str) -> str:
    """The same action a quarter turn clockwise: ``right`` becomes ``down``, ``drop-right``
    ``drop-down``; an action named after no direction stays as it is."""
    word = direction_word(action)
    if word is None:
        return action
    return action[:len(action) - len(word)] + MOVES[(MOVES.index(word) + 1) % 4]


@dataclass(frozen=True, order=True)
class Rule:
    """One causal rule; hashable, so that evidence can be kept beside it."""

    action: str
    inventory: tuple[int, ...]
    conditions: tuple[Condition, ...]
    result: str
    reward: int
    inventory_after: tuple[int, ...]
    where: Optional[Pos] = None
    """Only without spatial equivariance: the map cell this rule is tied to."""

    # Written out rather than generated: the dataclass's own run as interpreted Python even
    # where this module is compiled, and a step makes a handful of rules and looks rules up
    # in the knowledge dozens of times. They do what the generated ones do; the hash, the
    # same value, is worked out once and kept beside the fields (as ``cause_key`` is).
    def __init__(self, action: str, inventory: tuple[int, ...],
                 conditions: tuple[Condition, ...], result: str, reward: int,
                 inventory_after: tuple[int, ...], where: Optional[Pos] = None) -> None:
        put = object.__setattr__
        put(self, "action", action)
        put(self, "inventory", inventory)
        put(self, "conditions", conditions)
        put(self, "result", result)
        put(self, "reward", reward)
        put(self, "inventory_after", inventory_after)
        put(self, "where", where)

    def __hash__(self) -> int:
        kept = self.__dict__.get("_hash")
        if kept is None:
            kept = hash((self.action, self.inventory, self.conditions, self.result,
                         self.reward, self.inventory_after, self.where))
            object.__setattr__(self, "_hash", kept)
        return kept

    def __reduce__(self) -> tuple:
        # the fields alone: what is kept beside them is worked out again where it is needed
        # (a hash kept in one process is not the hash in another)
        return (Rule, (self.action, self.inventory, self.conditions, self.result,
                       self.reward, self.inventory_after, self.where))

    def __eq__(self, other: object) -> bool:
        if other is self:
            return True
        if other.__class__ is not self.__class__:
            return NotImplemented
        return (self.conditions == other.conditions and self.action == other.action
                and self.result == other.result and self.inventory == other.inventory
                and self.reward == other.reward
                and self.inventory_after == other.inventory_after
                and self.where == other.where)

    def involves(self, glyph: str) -> bool:
        return self.result == glyph or any(value == glyph for _, _, value in self.conditions)

    def changes_values(self) -> bool:
        """Whether the rule foresees a reward or a change of the inventory."""
        return self.reward != 0 or self.inventory_after != self.inventory

    def is_no_change(self) -> bool:
        """Whether the rule predicts that its cell and the values stay as they are."""
        here = next((v for dr, dc, v in self.conditions if dr == 0 and dc == 0), None)
        return here == self.result and not self.changes_values()

    def on_axis(self) -> bool:
        """Whether every precondition lies on the axis the action moves along."""
        axis = AXIS.get(direction_word(self.action) or "")
        if axis is None:
            return True
        return all((dr if axis == 0 else dc) == 0 for dr, dc, _ in self.conditions)

    def agent_diagonal(self, agent: str) -> bool:
        """Whether this is a two-cell rule with the agent diagonally next to the rule's cell:
        something the agent may have caused by stepping next to it, beside its line of
        movement, where off-axis preconditions are the point and not noise."""
        return len(self.conditions) == 2 and any(
            value == agent and dr and dc for dr, dc, value in self.conditions)

    def rotated(self) -> "Rule":
        """The same rule a quarter turn clockwise: right becomes down, (dr, dc) becomes (dc, -dr).
        Worked out once per rule and kept beside its fields, as :meth:`cause_key` is: every
        step weighs the turns of each rule it counts, and makes the turns of each it makes."""
        turn = self.__dict__.get("_turned")
        if turn is None:
            conditions = tuple(sorted((dc, -dr, value) for dr, dc, value in self.conditions))
            turn = Rule(turned(self.action), self.inventory, conditions, self.result,
                        self.reward, self.inventory_after, self.where)
            object.__setattr__(self, "_turned", turn)
        return turn

    def for_action(self, action: str) -> "Rule":
        return Rule(action, self.inventory, self.conditions, self.result, self.reward,
                    self.inventory_after, self.where)

    def same_cause(self) -> tuple:
        """What two competing rules share: everything before the arrow."""
        return (self.action, self.inventory, self.conditions, self.where)

    def cause_key(self) -> str:
        """:meth:`same_cause` written out, equal for equal causes in any process: worked out
        once per rule and kept beside its fields (not one of them). Choosing the rules to
        plan with groups every rule by its cause at every step, and a string keeps its hash
        where a tuple of tuples is hashed again at every lookup."""
        key = self.__dict__.get("_cause")
        if key is None:
            key = repr(self.same_cause())
            object.__setattr__(self, "_cause", key)
        return key

    def notation(self) -> str:
        """The paper's notation, with offsets printed as ``c[dx, dy]``."""
        inventory = ",".join(str(v) for v in self.inventory)
        after = ",".join(str(v) for v in self.inventory_after)
        cells = ", ".join(f"c[{dc:2d},{dr:2d}]='{value}'"
                          for dr, dc, value in sorted(self.conditions, key=lambda c: (c[1], c[0])))
        where = f", at({self.where[1]},{self.where[0]})" if self.where else ""
        return (f"<(v=[{inventory}], {cells}{where}, ^{self.action}) => "
                f"(v=[{after}], c[ 0, 0]='{self.result}', R(r)={self.reward})>")


@dataclass
class Evidence:
    """Positive and negative evidence of one rule, as in non-axiomatic logic."""

    positive: int = 1
    negative: int = 0

    @property
    def total(self) -> int:
        return self.positive + self.negative

    @property
    def frequency(self) -> float:
        return self.positive / self.total if self.total else 0.5

    @property
    def confidence(self) -> float:
        return self.total / (self.total + 1)

    @property
    def expectation(self) -> float:
        # the frequency and the confidence above, worked out here at once: planning reads
        # every rule's expectation at every step
        total = self.positive + self.negative
        frequency = self.positive / total if total else 0.5
        return (frequency - 0.5) * (total / (total + 1)) + 0.5

    def add(self, positive: bool, cap: int) -> None:
        """One more observation; at the cap it replaces one of the other sign instead, so that
        old evidence can be unlearned in a world that changes."""
        if positive:
            if self.total >= cap:
                if self.negative == 0:
                    return
                self.negative -= 1
            self.positive += 1
        else:
            if self.total >= cap:
                if self.positive == 0:
                    return
                self.positive -= 1
            self.negative += 1
