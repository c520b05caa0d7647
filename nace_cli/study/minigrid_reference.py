"""The best a MiniGrid episode can do: breadth-first search over copies of the environment,
with its layout known, for the fewest MiniGrid actions to a reward.

This is MiniGrid's all-knowing reference, the ceiling that the agent's episode reward is read
against. It reads the environment's internals by design and lives apart from the agent. The
search counts MiniGrid's own actions (turns, forward, pick up, drop, toggle), so it is optimal
for MiniGrid's reward (``1 - 0.9 * steps / max_steps``), whatever action mode the agent uses.

Where it is not the ceiling:

- environments with randomness after the reset (moving obstacles): every copy carries the
  environment's random generator, so the search sees the future the generator holds for each
  sequence of actions. That is more than any agent can know; its figure is an upper bound.
- a search that runs out of states (``max_states``) before it finds a reward reports 0.
"""

from __future__ import annotations

import copy
from collections import deque

from nace_cli.adapters.minigrid import quiet
from nace_cli.errors import MissingExtraError

MAX_STATES = 200_000
"""Most distinct states one search visits."""


def best_episode_reward(env_id: str, seed: int, max_states: int = MAX_STATES) -> float:
    """MiniGrid's best reward for the layout that ``reset(seed)`` gives: the reward of the
    shortest sequence of MiniGrid actions that earns one (0 where none is found)."""
    try:
        with quiet():
            import gymnasium
            import minigrid  # noqa: F401  (importing it registers the environments)
    except ImportError:
        raise MissingExtraError("the MiniGrid reference", "minigrid") from None
    with quiet():
        env = gymnasium.make(env_id, disable_env_checker=True).unwrapped
        env.reset(seed=seed)
        return _search(env, max_states)


def _key(env) -> tuple:
    held = env.carrying
    return (tuple(env.agent_pos), env.agent_dir,
            None if held is None else tuple(held.encode()), env.grid.encode().tobytes())


def _search(env, max_states: int) -> float:
    queue, seen = deque([env]), {_key(env)}
    actions = range(int(env.action_space.n))
    while queue and len(seen) < max_states:
        state = queue.popleft()
        for action in actions:
            child = copy.deepcopy(state)
            _, reward, terminated, truncated, _ = child.step(action)
            if reward > 0:
                return float(reward)
            if terminated or truncated:
                continue
            key = _key(child)
            if key in seen:
                continue
            seen.add(key)
            queue.append(child)
    return 0.0
