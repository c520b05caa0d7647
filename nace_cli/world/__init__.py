"""The grid simulator: level files, object types and the environment interface."""

from nace_cli.world.env import Environment, EnvSpec, Observation
from nace_cli.world.level import Level, load_level, parse_level, resolve_level, shipped_level_names
from nace_cli.world.simulator import GridWorld

__all__ = ["Environment", "EnvSpec", "GridWorld", "Level", "Observation", "load_level",
           "parse_level", "resolve_level", "shipped_level_names"]
