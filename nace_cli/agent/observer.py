"""Observer: writes what the agent sees into its map and finds what changed and what it failed
to predict (the sets of section 3.4 of the paper)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterable, Optional

import numpy as np

from nace_cli.agent.state import PAD, UNKNOWN, UNKNOWN_GLYPH, Belief
from nace_cli.world.env import Observation


@dataclass
class StepChanges:
    """One step as the agent saw it; cell arrays are ``(height, width)``, without padding."""

    action: Optional[str]
    before: np.ndarray
    """The padded map before the step."""
    after: np.ndarray
    """The padded map after the step."""
    attended: np.ndarray
    """Cells seen both now and a step ago: the only ones that count."""
    changed: np.ndarray
    """Known before, seen changed now."""
    mismatched: np.ndarray
    """Predicted otherwise than seen, or predicted by rules that matched only in part."""
    values_before: tuple[int, ...]
    values_after: tuple[int, ...]
    agent_before: tuple[int, int]
    agent_after: Optional[tuple[int, int]] = None
    """Where the environment says the agent is after the step (None: not given)."""

    @property
    def reward(self) -> int:
        return self.values_after[0] - self.values_before[0]

    @property
    def inventory_before(self) -> tuple[int, ...]:
        return self.values_before[1:]

    @property
    def inventory_after(self) -> tuple[int, ...]:
        return self.values_after[1:]

    @property
    def nothing_happened(self) -> bool:
        return not self.changed.any() and self.values_before == self.values_after

    @property
    def showed_new(self) -> bool:
        """Whether the step showed a cell the map held nothing of before."""
        return bool(((self.before == UNKNOWN) & (self.after != UNKNOWN)).any())

    def as_done(self, action: str, expected: Optional[np.ndarray],
                unsure: Iterable[tuple[int, int]] = ()) -> "StepChanges":
        """The same step, as if ``action`` had been chosen and ``expected`` (padded) foreseen
        for it, ``unsure`` the cells it foresaw only in part: what failed is worked out again
        against that prediction, as :func:`observe` does."""
        height, width = self.attended.shape
        if expected is None:
            mismatched = np.zeros_like(self.changed)
        else:
            predicted = expected[PAD:PAD + height, PAD:PAD + width]
            seen = self.after[PAD:PAD + height, PAD:PAD + width]
            mismatched = self.attended & (predicted != UNKNOWN) & (predicted != seen)
        for cell in unsure:
            if 0 <= cell[0] < height and 0 <= cell[1] < width and self.attended[cell]:
                mismatched[cell] = True
        return replace(self, action=action, mismatched=mismatched)


def observe(belief: Belief, observation: Observation, action: Optional[str],
            expected: Optional[np.ndarray], state_tracking: bool = True,
            unsure: Iterable[tuple[int, int]] = (),
            foreseen: Iterable[tuple[int, int]] = ()) -> StepChanges:
    """Update ``belief`` from ``observation``; ``expected`` is the padded map the agent predicted
    for this step (None when it predicted nothing), ``unsure`` the cells it predicted with rules
    that matched only in part: those count as mispredicted even where the guess came true, since
    the agent did not know. ``foreseen`` are the cells the agent predicted with certainty: where
    it cannot see them now, it takes the prediction for the truth (a cat that walked out of view
    goes on walking in the agent's map, instead of standing where it was last seen), but for
    the agent itself, which is where the observation says it is."""
    before = belief.grid.copy()
    seen_before = belief.seen_now.copy()
    values_before = belief.values
    agent_before = belief.agent
    if not state_tracking:
        belief.grid[:] = UNKNOWN
    codebook = belief.codebook
    top, left = observation.origin
    seen = np.zeros_like(belief.seen_now)
    window = observation.window
    if window:  # written at once, a row shorter than the longest one ending in unseen cells
        width = max(len(row) for row in window)
        code, known = codebook.code, codebook.codes
        codes = np.array([known.get(glyph) or code(glyph)
                          for glyph in "".join(row.ljust(width, UNKNOWN_GLYPH) for row in window)],
                         dtype=np.uint8).reshape(len(window), width)
        visible = codes != UNKNOWN  # '.' inside a window: a cell hidden from view (behind a wall)
        belief.grid[PAD + top:PAD + top + len(window), PAD + left:PAD + left + width][visible] = \
            codes[visible]
        seen[top:top + len(window), left:left + width] = visible
    if expected is not None and state_tracking:
        # the agent is where the environment says it is, and nowhere else: where it was
        # foreseen to go, out of view now (a slip turned it away), it did not go
        me = belief.grid[PAD + observation.agent[0], PAD + observation.agent[1]]
        for r, c in foreseen:
            if 0 <= r < belief.height and 0 <= c < belief.width and not seen[r, c] and \
                    expected[PAD + r, PAD + c] != me:
                belief.grid[PAD + r, PAD + c] = expected[PAD + r, PAD + c]
    belief.time += 1
    belief.last_seen[seen] = belief.time
    belief.seen_now = seen
    belief.values = tuple(observation.values)
    belief.agent = observation.agent

    inner = (slice(PAD, PAD + belief.height), slice(PAD, PAD + belief.width))
    old, new = before[inner], belief.grid[inner]
    attended = seen & seen_before
    changed = attended & (old != UNKNOWN) & (old != new)
    if expected is None:
        mismatched = np.zeros_like(changed)
    else:
        predicted = expected[inner]
        mismatched = attended & (predicted != UNKNOWN) & (predicted != new)
    for cell in unsure:
        if 0 <= cell[0] < belief.height and 0 <= cell[1] < belief.width and attended[cell]:
            mismatched[cell] = True
    return StepChanges(action, before, belief.grid.copy(), attended, changed, mismatched,
                       values_before or tuple(observation.values), tuple(observation.values),
                       agent_before, observation.agent)
