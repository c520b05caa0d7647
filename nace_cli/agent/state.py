"""The agent's belief: a bird's-eye map with unknown cells, the values vector, and when each
cell was last seen.

The map is kept padded by ``PAD`` unknown cells on every side, so that rule offsets (at most
``PAD`` cells from a focus cell) never leave the array; the predictor and planner work on its
flat bytes, where the cell ``(r, c)`` sits at ``(r + PAD) * padded_width + c + PAD``.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

UNKNOWN = 0
UNKNOWN_GLYPH = "."
PAD = 4


class Codebook:
    """Small integer codes for glyphs, in the order they were first seen; 0 is unknown."""

    def __init__(self) -> None:
        self.glyphs: list[str] = [UNKNOWN_GLYPH]
        self.codes: dict[str, int] = {UNKNOWN_GLYPH: UNKNOWN}

    def code(self, glyph: str) -> int:
        code = self.codes.get(glyph)
        if code is None:
            if len(self.glyphs) >= 255:
                raise ValueError("more than 254 distinct glyphs")
            code = self.codes[glyph] = len(self.glyphs)
            self.glyphs.append(glyph)
        return code

    def glyph(self, code: int) -> str:
        return self.glyphs[code]


class Belief:
    """What the agent holds to be true of the world now."""

    def __init__(self, shape: tuple[int, int], codebook: Codebook) -> None:
        self.height, self.width = shape
        self.codebook = codebook
        self.padded_width = self.width + 2 * PAD
        self.grid = np.zeros((self.height + 2 * PAD, self.padded_width), dtype=np.uint8)
        self.last_seen = np.full(shape, -1, dtype=np.int64)
        self.seen_now = np.zeros(shape, dtype=bool)
        self.values: tuple[int, ...] = ()
        self.agent: tuple[int, int] = (0, 0)
        self.time = 0

    @property
    def inner(self) -> np.ndarray:
        """The map without its padding (a view)."""
        return self.grid[PAD:PAD + self.height, PAD:PAD + self.width]

    @property
    def inventory(self) -> tuple[int, ...]:
        return self.values[1:]

    def flat(self, pos: tuple[int, int]) -> int:
        return (pos[0] + PAD) * self.padded_width + pos[1] + PAD

    def unflat(self, index: int) -> tuple[int, int]:
        r, c = divmod(index, self.padded_width)
        return r - PAD, c - PAD

    def cells(self) -> bytes:
        return self.grid.tobytes()

    def rows(self, cells: Optional[bytes] = None) -> list[str]:
        """The map (or a predicted one, as flat padded ``cells``) as glyph rows, unknown cells
        as '.'."""
        grid = self.grid if cells is None else \
            np.frombuffer(cells, dtype=np.uint8).reshape(self.grid.shape)
        glyphs = self.codebook.glyphs
        return ["".join(glyphs[code] for code in row)
                for row in grid[PAD:PAD + self.height, PAD:PAD + self.width]]

    def forget(self) -> None:
        """A new episode: the map is cleared, the clock and what was learned stay."""
        self.grid[:] = UNKNOWN
        self.last_seen[:] = -1
        self.seen_now[:] = False

    def unlearn(self, cells: np.ndarray) -> None:
        """Take back what was believed of ``cells`` (a mask of the map): unknown again."""
        self.inner[cells] = UNKNOWN
        self.last_seen[cells] = -1


class FirstSight:
    """What each cell held when it was first seen in an episode, and when: the layout the
    episode began with, as far as the agent saw it before changing it. Kept with the view
    the episode began with, so that an episode that begins with the same view can be
    believed to begin with the same layout, until a cell is seen to hold something else."""

    def __init__(self, belief: Belief) -> None:
        self.grid = np.zeros_like(belief.grid)
        self.time = np.full(belief.last_seen.shape, -1, dtype=np.int64)
        self.start: Optional[tuple] = None
        """The first observation of the episode: where the agent was and what it saw."""
        self.recalled = np.zeros(belief.last_seen.shape, dtype=bool)
        """The cells the map holds from an earlier episode, not seen in this one yet."""

    def begin(self, start: tuple) -> bool:
        """A new episode that begins with ``start``; True when the last one began so too
        (then what was seen then is kept and added to), else it starts over."""
        self.recalled[:] = False
        if start == self.start:
            return True
        self._clear(start)
        return False

    def recall(self, belief: Belief) -> None:
        """Make ``belief`` hold the map as first seen, each cell seen when it was then; those
        cells count as recalled until they are seen in this episode."""
        belief.grid[:] = self.grid
        belief.last_seen[:] = self.time
        self.recalled = self.time >= 0

    def _clear(self, start: Optional[tuple]) -> None:
        self.grid[:] = UNKNOWN
        self.time[:] = -1
        self.start = start

    def note(self, belief: Belief) -> None:
        """Keep what ``belief`` sees now of the cells not seen before, but the agent's own:
        it moves on, and the cell it stands on is seen first with the agent in it. Where a
        cell recalled from an earlier episode is seen to hold something else, this is
        another layout: the rest of what was recalled is unknown again, and what was kept
        is let go."""
        inner = self.grid[PAD:PAD + belief.height, PAD:PAD + belief.width]
        seen = belief.seen_now.copy()
        seen[belief.agent] = False  # it stands where the floor was seen
        if self.recalled.any():
            self.recalled[belief.agent] = False
            if (seen & self.recalled & (belief.inner != inner)).any():
                belief.unlearn(self.recalled & ~seen)
                self.recalled[:] = False
                self._clear(None)
            else:
                self.recalled &= ~seen
        fresh = seen & (inner == UNKNOWN)
        inner[fresh] = belief.inner[fresh]
        self.time[fresh] = belief.time


class Constants:
    """What each cell held when first seen in every episode so far: where that was the same
    in each of at least :data:`EPISODES` episodes, the cell is taken to begin every episode
    so (the walls around a room), whatever else changes from one episode to the next."""

    EPISODES = 2
    """Episodes a cell must have been first seen in, holding the same each time."""

    def __init__(self, belief: Belief) -> None:
        self.value = np.zeros(belief.last_seen.shape, dtype=np.uint8)
        self.episodes = np.zeros(belief.last_seen.shape, dtype=np.int64)
        self.varied = np.zeros(belief.last_seen.shape, dtype=bool)

    def fold(self, first: FirstSight, since: int) -> None:
        """Take in the episode that began at ``since``: the cells ``first`` saw in it."""
        height, width = self.value.shape
        inner = first.grid[PAD:PAD + height, PAD:PAD + width]
        seen = (first.time >= since) & (inner != UNKNOWN)
        self.varied |= seen & (self.episodes > 0) & (inner != self.value)
        self.value[seen & (self.episodes == 0)] = inner[seen & (self.episodes == 0)]
        self.episodes[seen] += 1

    def recall(self, belief: Belief) -> None:
        """Make ``belief`` hold, where it holds nothing, what every episode began with; the
        cells stay unseen (as long ago as cells never seen) until the agent sees them."""
        held = (self.episodes >= self.EPISODES) & ~self.varied & (belief.inner == UNKNOWN)
        belief.inner[held] = self.value[held]
