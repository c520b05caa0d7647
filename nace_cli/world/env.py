"""The environment interface where a world and an agent meet, and nothing more.

An environment has a :class:`EnvSpec` (what the agent is told before it starts), ``reset(seed)``
and ``step(action)``; both return an :class:`Observation`. Cell values are one-character glyphs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Optional, Protocol

Pos = tuple[int, int]


@dataclass(frozen=True)
class EnvSpec:
    """What an agent knows of a world before acting in it."""

    name: str
    actions: tuple[str, ...]
    """The action names. ``left``, ``right``, ``up`` and ``down`` move that way; an action
    named ``VERB-DIRECTION`` (``drop-left``) is done facing that way without moving there.
    Agents may read the direction in a name (``agent.rules.direction_word``), never the verb."""
    value_names: tuple[str, ...]
    """Names of the values vector: the score first, then inventory items."""
    map_shape: tuple[int, int]
    view: tuple[int, int]
    symmetric: bool
    action_independent: bool
    objective: Optional[tuple[str, str, Pos]]
    """A desired arrangement: glyph, second glyph, offset ``(drow, dcol)`` of the second."""
    glyph_names: tuple[tuple[str, str], ...] = ()
    """``(glyph, object name)`` pairs, for people reading the agent's rules."""
    value_labels: tuple[tuple[str, int, str], ...] = ()
    """``(value name, value, what it means)``, for people, where a value is a code (what is
    carried) rather than a count."""


@dataclass(frozen=True)
class Observation:
    """What the agent sees after a reset or a step."""

    window: tuple[str, ...]
    """Rows of glyphs inside the view window (clipped at the map's edge); ``.`` marks a cell
    inside the window that is hidden from view (an egocentric view's occluded cells)."""
    origin: Pos
    """Map coordinates ``(row, col)`` of ``window[0][0]``."""
    agent: Pos
    values: tuple[int, ...]
    reward: int
    episode_end: bool
    events: tuple[str, ...] = ()
    """A narration of the step for logs and people; not part of what the agent learns from."""
    timesteps: int = 1
    """Environment timesteps the step took (an adapter may make one action of several)."""
    timed_out: bool = False
    """The episode ended because its time ran out, not because of what happened in it."""
    unfinished: bool = False
    """The environment did only part of the action: a MiniGrid move that ended with its turns
    (the way had changed, or was not seen yet) and never stepped forward."""
    objectives: int = 0
    """Times the step brought about the level's objective arrangement (the cup above the
    table), however briefly; for people and evaluations, not part of what the agent learns
    from (it knows the objective from its spec)."""
    payoff: Optional[float] = None
    """The environment's own reward for the step where it has one besides ``reward`` (MiniGrid's
    time-discounted reward); what an evaluation records. Not part of what the agent learns from."""

    def cells(self) -> Iterator[tuple[Pos, str]]:
        top, left = self.origin
        for r, row in enumerate(self.window):
            for c, glyph in enumerate(row):
                yield (top + r, left + c), glyph


class Environment(Protocol):
    spec: EnvSpec

    def reset(self, seed: Optional[int] = None) -> Observation: ...

    def step(self, action: str) -> Observation: ...
