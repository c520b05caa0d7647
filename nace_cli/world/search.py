"""Breadth-first search over copies of the simulator's own state: the shortest way to a gain.

This is the level's true physics with a full view, which no learning agent has: it serves the
all-knowing reference (``study/reference.py``) and the level generators' check that a map can
be solved. The agent never uses it.

A *gain* is a step that earns a reward, or brings about the level's objective arrangement,
where the rewards along the way, that one included, sum to 0 or more (food behind a fence is
a gain: -1, then +1, and the way is clear from then on).
Random draws in the copies come from a generator of the search's own: the search knows the
physics, not the dice, so where a step respawns something at random the copy's guess of where
is only a guess, and a caller replans when the world turns out otherwise.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Optional

import numpy as np

from nace_cli.world.simulator import GridWorld

SEARCH_SEED = 0
"""Seed of the copies' random draws: the search's own guesses, the same in every search."""


@dataclass(frozen=True)
class Found:
    """The outcome of one search."""

    plan: tuple[str, ...]
    """Actions to the nearest gain; empty if none was found within the budget."""
    expected: tuple[tuple, ...]
    """The state key expected after each action of the plan."""
    states: int
    """Distinct states visited."""
    net: int
    """Rewards summed along the plan."""


def shortest_gain(world: GridWorld, horizon: int = 100, max_states: int = 50_000,
                  credit: int = 1) -> Found:
    """The shortest plan from ``world``'s present state to a gain, at most ``horizon`` steps,
    visiting at most ``max_states`` distinct states; ``world`` itself is not changed.

    A way may run up to ``credit`` points of loss before the gains that pay for them (a
    fence crossed on the way to the food beyond it); with more, the queue fills with maps
    that differ only by which fences are gone."""
    rng = np.random.default_rng(SEARCH_SEED)
    actions = world.spec.actions
    seen = {world.state_key()}
    # (state, the way there as linked (action, key, previous) cells, net reward so far, depth)
    frontier: deque = deque([(world, None, 0, 0)])
    while frontier:
        state, way, net, depth = frontier.popleft()
        if depth >= horizon:
            continue
        for action in actions:
            child = state.copy(rng)
            observation = child.step(action)
            gained = net + observation.reward
            key = child.state_key()
            if gained >= 0 and (observation.reward > 0 or observation.objectives > 0):
                plan, expected = _unwind((action, key, way))
                return Found(plan, expected, len(seen), gained)
            if observation.episode_end or key in seen or gained < -credit:
                continue
            seen.add(key)
            if len(seen) >= max_states:
                return Found((), (), len(seen), 0)
            frontier.append((child, (action, key, way), gained, depth + 1))
    return Found((), (), len(seen), 0)


def _unwind(way: Optional[tuple]) -> tuple[tuple[str, ...], tuple[tuple, ...]]:
    actions, keys = [], []
    while way is not None:
        action, key, way = way
        actions.append(action)
        keys.append(key)
    return tuple(reversed(actions)), tuple(reversed(keys))
