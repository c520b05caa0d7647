"""What a command runs on: a shipped level, a level file, or ``minigrid:ENV_ID``, opened as an
environment the agent can use, in one place for every command."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterator, Optional

from nace_cli.agent.config import AgentConfig
from nace_cli.errors import TargetError
from nace_cli.world.env import Environment
from nace_cli.world.level import resolve_level

if TYPE_CHECKING:  # the agent and the simulator need numpy; imported when a run begins
    from nace_cli.agent.agent import NaceAgent
    from nace_cli.agent.knowledge_file import SavedKnowledge
    from nace_cli.world.level import Level

MINIGRID_PREFIX = "minigrid:"
GENERATE_PREFIX = "generate:"
TARGET_HELP = ("A level file, the name of a shipped level (see `nace levels`), "
               "generate:KIND[:width=W,height=H,seed=S,COUNT=N...] for a generated level (as "
               "`nace generate` makes it), or minigrid:ENV_ID[:fresh_steps=0,unseen_steps=0] "
               "(e.g. minigrid:MiniGrid-DoorKey-8x8-v0; needs the minigrid extra).")
ADAPTER_SWITCHES = ("fresh_steps", "unseen_steps")
"""The MiniGrid adapter's switches a ``minigrid:`` target may set (docs/minigrid.md)."""


@dataclass(frozen=True)
class Target:
    """An opened target: the environment, and the name its knowledge files are keyed by."""

    env: Environment
    name: str
    """The level's name, or the MiniGrid environment id."""
    episodic: bool = True
    """Whether its episodes end (MiniGrid's always do; a level's only with an episode length
    or an object whose last one ends it): an evaluation scores the two differently."""


def is_minigrid(text: str) -> bool:
    return text.startswith(MINIGRID_PREFIX)


def open_target(text: str, slippery: Optional[float] = None,
                actions: Optional[str] = None) -> Target:
    """Open ``text`` as an environment; a bad target is a one-line :class:`NaceError`.
    ``actions`` is a MiniGrid action mode (``adapters.minigrid.ACTION_MODES``); a level has
    its own actions."""
    if actions is not None and not is_minigrid(text):
        raise TargetError(f"--actions chooses a MiniGrid action mode; '{text}' is not a "
                          f"minigrid: target (a level has the actions its file gives)")
    if is_minigrid(text):
        from nace_cli.adapters.minigrid import MiniGridWorld  # needs the minigrid extra

        env_id, _, given = text[len(MINIGRID_PREFIX):].partition(":")
        env_id = env_id.strip()
        if not env_id:
            raise TargetError("minigrid: needs an environment id, e.g. "
                              "minigrid:MiniGrid-Empty-8x8-v0")
        env = MiniGridWorld(env_id, slippery=slippery, actions=actions,
                            **adapter_switches(text, given))
        return Target(env, env.spec.name)
    from nace_cli.world.simulator import GridWorld

    level = generated_level(text) if text.startswith(GENERATE_PREFIX) else resolve_level(text)
    episodic = level.episode_length is not None or level.ends_when_gone is not None
    return Target(GridWorld(level, slippery=slippery), level.name, episodic)


def _settings(given: str) -> Iterator[tuple[str, str, str, str]]:
    """Each ``NAME=VALUE`` of a comma-separated list after a target's kind or id: the item as
    written, its name (``-`` read as ``_``), whether it has ``=``, and its value."""
    for item in filter(None, (part.strip() for part in given.split(","))):
        name, equals, value = (part.strip() for part in item.partition("="))
        yield item, name.replace("-", "_"), equals, value


def adapter_switches(text: str, given: str) -> dict[str, bool]:
    """The switches ``NAME=0`` or ``NAME=1, ...`` after a MiniGrid id, by name."""
    switches: dict[str, bool] = {}
    for item, name, equals, value in _settings(given):
        if name not in ADAPTER_SWITCHES:
            raise TargetError(f"{text}: no adapter switch {name!r} (switches: "
                              f"{', '.join(ADAPTER_SWITCHES)})")
        if not equals or value not in ("0", "1"):
            raise TargetError(f"{text}: {item!r} is not {name}=0 or {name}=1")
        switches[name] = value == "1"
    return switches


def generated_level(text: str) -> "Level":
    """The level that ``generate:KIND[:NAME=VALUE,...]`` names: ``nace generate KIND`` with
    those options (width, height, seed and the kind's counts)."""
    from nace_cli.world.level import parse_level

    kind, _, given = text[len(GENERATE_PREFIX):].partition(":")
    options: dict[str, int] = {}
    for item, name, equals, value in _settings(given):
        try:
            options[name] = int(value)
        except ValueError:
            raise TargetError(f"{text}: {item!r} is not NAME=WHOLE_NUMBER") from None
        if not equals or not name:
            raise TargetError(f"{text}: {item!r} is not NAME=WHOLE_NUMBER")
        if name == "kind":
            raise TargetError(f"{text}: the kind comes first, generate:KIND:...")
    return parse_level(_generated_text(kind.strip(), tuple(sorted(options.items()))),
                       source=text)


@functools.lru_cache(maxsize=32)
def _generated_text(kind: str, options: tuple) -> str:
    from nace_cli.world.generate import generate

    return generate(kind, **dict(options))


def new_agent(target: Target, config: AgentConfig, seed: int,
              saved: Optional[SavedKnowledge] = None) -> NaceAgent:
    """The agent of one run on ``target``, from no knowledge or from ``saved``; ``seed`` fixes
    its choices (the environment's seed is given at its first reset)."""
    from nace_cli.agent.agent import NaceAgent

    return NaceAgent(target.env.spec, config, seed=seed,
                     knowledge=saved.knowledge if saved else None,
                     focus=saved.focus if saved else None)
