"""The grid simulator: level files, object types and the environment interface."""

from nace_cli.world.env import Environment, EnvSpec, Observation
from nace_cli.world.level import Level, load_level, parse_level, resolve_level, shipped_level_names


def __getattr__(name: str):
    # the simulator needs numpy: it is imported when first asked for, so that reading a level
    # file (``nace levels``) does not wait for it
    if name == "GridWorld":
        from nace_cli.world.simulator import GridWorld

        return GridWorld
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["Environment", "EnvSpec", "GridWorld", "Level", "Observation", "load_level",
           "parse_level", "resolve_level", "shipped_level_names"]
