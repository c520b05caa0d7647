"""The all-knowing reference: plays a level with its true physics and a full view.

It is the ceiling a map's score is read against, and it reads the simulator's internals by
design, which is why it lives here and not beside the agent. Each step it follows the shortest
way to the nearest gain that a breadth-first search over copies of the simulator's state
finds (``world/search.py``), and searches again whenever the world is not in the state that
search expected: after a random respawn, a slip, or the plan's end. Where the world is
deterministic, following the plan is the same as searching again each step, and cheaper.

Where it is not optimal:

- it is greedy: the nearest gain first, never a longer way to two gains; a way may cross
  one loss (a fence) when the gain beyond pays for it, never more, and the fence it clears
  counts for nothing in the choice;
- it does not know the dice: where food will reappear is a guess until it does;
- the search is bounded (``horizon`` steps deep, ``max_states`` states); past that it walks
  at random (seeded, never into a loss) for ``retry_after`` steps, then searches again,
  waiting twice as long after each search in a row that finds nothing. On soccer fields of
  24 x 12 with six balls the budget is often spent before a way to the goal is found (the
  queue holds every arrangement of the balls the agent's walk can make);
- a move that enables a later gain but earns nothing itself within the horizon (taking a
  key for a door farther than that) is never made.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Optional

if TYPE_CHECKING:  # the command's options need ReferenceConfig long before a run needs these
    import numpy as np

    from nace_cli.runner import RunResult
    from nace_cli.world.simulator import GridWorld

SEARCH = "SEARCH"
"""The behaviour of a step on a plan to a gain."""
WANDER = "WANDER"
"""The behaviour of a step taken at random, when no gain is within the search's reach."""


@dataclass(frozen=True)
class ReferenceConfig:
    """The reference's search budget."""

    horizon: int = 100
    """Deepest plan searched, as the agent's."""
    max_states: int = 50_000
    """Most distinct states one search visits."""
    retry_after: int = 10
    """Steps walked at random after a search that found no gain, before the next search;
    doubled after each search in a row that finds none."""


def run_reference(world: GridWorld, steps: int, seed: int,
                  config: ReferenceConfig = ReferenceConfig(),
                  on_step: Optional[Callable[[int, int], None]] = None) -> RunResult:
    """Play ``steps`` steps of ``world`` from ``reset(seed)``; ``on_step(step, score)``
    after each. Episodes restart as they end, as in an agent's run."""
    import numpy as np

    from nace_cli.runner import RunResult
    from nace_cli.world.search import shortest_gain

    rng = np.random.default_rng([seed, 2])
    result = RunResult(level=world.spec.name, seed=seed)
    result.behaviours.clear()
    result.behaviours.update({SEARCH: 0, WANDER: 0})
    names = world.spec.value_names
    tick = time.perf_counter()
    world.reset(seed)
    result.seconds += time.perf_counter() - tick
    plan: list[str] = []
    expected: list[tuple] = []
    episode_score = 0
    wander = 0
    failures = 0  # searches in a row that found no gain
    try:
        for _ in range(steps):
            tick = time.perf_counter()
            if wander:
                wander -= 1
            elif not plan or expected[0] != world.state_key():
                found = shortest_gain(world, config.horizon, config.max_states)
                plan, expected = list(found.plan), list(found.expected)
                expected.insert(0, world.state_key())
                failures = 0 if plan else failures + 1
                wander = 0 if plan else config.retry_after * 2 ** (failures - 1)
            if plan and not wander:
                action, behaviour = plan.pop(0), SEARCH
                expected.pop(0)
            else:
                action, behaviour = _harmless_action(world, rng), WANDER
            observation = world.step(action)
            number = result.count(behaviour, observation, names)
            episode_score = observation.values[0]
            if observation.episode_end:
                result.score += episode_score
                episode_score = 0
                result.episodes += 1
                world.reset()
                plan, expected = [], []
                wander = failures = 0  # a new episode may hold gains again
            elapsed = time.perf_counter() - tick
            result.seconds += elapsed
            result.slowest_step = max(result.slowest_step, elapsed)
            result.score_at[number] = result.score + episode_score
            if on_step is not None:
                on_step(number, result.score + episode_score)
    except KeyboardInterrupt:
        result.interrupted = True
    result.score += episode_score
    return result


def _harmless_action(world: GridWorld, rng: np.random.Generator) -> str:
    """An action drawn at random among those that lose nothing now (all, if every one does)."""
    actions = world.spec.actions
    import numpy as np

    harmless = [action for action in actions
                if world.copy(np.random.default_rng(0)).step(action).reward >= 0]
    choices = harmless or list(actions)
    return choices[int(rng.integers(len(choices)))]
