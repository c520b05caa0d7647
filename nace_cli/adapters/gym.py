"""nace levels as Gymnasium environments, for any other RL library (the ``gym`` extra: gymnasium,
which the ``minigrid`` and ``baselines`` extras bring too).

    import gymnasium
    env = gymnasium.make("nace_cli.adapters.gym:nace/food-v0")   # imports this module first
    env = nace_cli.adapters.gym.make("maps/mine.level", slippery=0.1)

Importing this module registers ``nace/LEVEL-v0`` for every shipped level. (Gymnasium 1.0
dropped the plugin entry points through which a package could register environments on
installation; ``MODULE:ID`` is its way to have ``gymnasium.make`` import the module that
registers them.)

The observation is what the agent of ``nace run`` sees, and nothing more: the view window,
centred on the agent, as integers (0 for a cell outside the map, ``k`` for the ``k``-th glyph
of the level's legend), and the values vector (score first, then what is carried). The action
space is ``Discrete`` over the level's actions, in their order. An episode terminates where the
level ends it, and is truncated where its time runs out; a level whose episodes never end is
cut by ``max_episode_steps`` where one is given. ``reset(seed=S)`` starts the world exactly as
``nace run --seed S`` does, so the same seed and actions give the same episode.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional, Union

from nace_cli.errors import MissingExtraError

try:
    import gymnasium
    from gymnasium import spaces
except ModuleNotFoundError:  # pragma: no cover - exercised without the extra
    raise MissingExtraError("nace levels as Gymnasium environments", "gym") from None
import numpy as np

from nace_cli.world.level import Level, resolve_level, shipped_level_names
from nace_cli.world.simulator import GridWorld

NAMESPACE = "nace"
OUTSIDE = 0
"""The code of a cell of the view window that lies outside the map."""
VALUE_BOUND = 2 ** 31 - 1
CELL_PIXELS = 8
"""Side of one cell in an ``rgb_array`` frame."""


class NaceEnv(gymnasium.Env):
    """One nace level behind Gymnasium's API."""

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 10}

    def __init__(self, level: Union[str, Path, Level], render_mode: Optional[str] = None,
                 slippery: Optional[float] = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: one of "
                             f"{', '.join(self.metadata['render_modes'])}, or None")
        self.level = level if isinstance(level, Level) else resolve_level(str(level))
        self.world = GridWorld(self.level, slippery=slippery)
        self.render_mode = render_mode
        self.codes = {glyph: code for code, (glyph, _) in enumerate(self.level.legend, start=1)}
        side, updown = self.level.view
        self.window_shape = (2 * updown + 1, 2 * side + 1)
        values = len(self.world.spec.value_names)
        self.observation_space = spaces.Dict({
            "view": spaces.Box(0, len(self.codes), self.window_shape, dtype=np.int64),
            "values": spaces.Box(-VALUE_BOUND, VALUE_BOUND, (values,), dtype=np.int64)})
        self.action_space = spaces.Discrete(len(self.world.spec.actions))
        self.actions = self.world.spec.actions
        self._colours = _palette(len(self.codes) + 1)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None:  # a seed of Gymnasium's own generator, itself seeded or not
            seed = int(self.np_random.integers(0, 2 ** 31 - 1))
        observation = self.world.reset(seed)
        return self._encode(observation), self._info(observation)

    def step(self, action):
        observation = self.world.step(self.actions[int(action)])
        ended = observation.episode_end
        return (self._encode(observation), float(observation.reward),
                ended and not observation.timed_out, ended and observation.timed_out,
                self._info(observation))

    def render(self) -> Union[str, np.ndarray, None]:
        if self.render_mode == "ansi":
            return "\n".join(self.world.render_rows()) + "\n"
        if self.render_mode == "rgb_array":
            codes = np.array([[self.codes.get(glyph, OUTSIDE) for glyph in row]
                              for row in self.world.render_rows()], dtype=np.int64)
            frame = self._colours[codes]
            return np.kron(frame, np.ones((CELL_PIXELS, CELL_PIXELS, 1), dtype=np.uint8))
        return None

    def _encode(self, observation) -> dict[str, np.ndarray]:
        view = np.full(self.window_shape, OUTSIDE, dtype=np.int64)
        side, updown = self.level.view
        (ar, ac), (top, left) = observation.agent, observation.origin
        for r, row in enumerate(observation.window):
            for c, glyph in enumerate(row):
                view[top + r - ar + updown, left + c - ac + side] = self.codes.get(glyph,
                                                                                   OUTSIDE)
        return {"view": view, "values": np.array(observation.values, dtype=np.int64)}

    @staticmethod
    def _info(observation) -> dict[str, Any]:
        return {"agent": observation.agent, "events": observation.events,
                "objectives": observation.objectives}


def _palette(count: int) -> np.ndarray:
    """``count`` distinct colours, black for the cells outside the map."""
    rng = np.random.default_rng(7)
    colours = rng.integers(40, 256, size=(count, 3)).astype(np.uint8)
    colours[OUTSIDE] = 0
    return colours


def env_id(level_name: str) -> str:
    return f"{NAMESPACE}/{level_name}-v0"


def make(level: Union[str, Path, Level], **options) -> NaceEnv:
    """The Gymnasium environment of a level: a level file, generated ones included, a shipped
    level's name, or a loaded :class:`Level`; ``options`` go to :class:`NaceEnv` (``slippery``,
    ``render_mode``). Wrap it in ``gymnasium.wrappers.TimeLimit`` to cut its episodes."""
    return NaceEnv(level, **options)


def register_levels() -> None:
    """Register ``nace/LEVEL-v0`` for every shipped level (again: no harm)."""
    for name in shipped_level_names():
        if env_id(name) not in gymnasium.registry:
            gymnasium.register(env_id(name), entry_point=NaceEnv, kwargs={"level": name})


register_levels()
