"""The ``nace`` command: parses arguments, builds a config, calls the library, renders."""

from __future__ import annotations

import functools
import sys
from typing import Callable, Optional

import typer
from rich.console import Console
from rich.table import Table

from nace_cli.errors import NaceError
from nace_cli.world.level import resolve_level, shipped_level_names

app = typer.Typer(
    help="NACE, the Non-Axiomatic Causal Explorer: an agent that learns ASCII grid worlds "
         "from scratch by inducing causal rules, and plans with them.",
    no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)

LEVEL_HELP = "A level file, or the name of a shipped level (see `nace levels`)."


def reports_errors(command: Callable) -> Callable:
    """Turn a NaceError into one line on stderr and exit code 2, never a traceback."""
    @functools.wraps(command)
    def run(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except NaceError as error:
            typer.echo(f"nace: error: {error}", err=True)
            raise typer.Exit(2) from None
    return run


@app.command("levels")
@reports_errors
def levels_command() -> None:
    """List the shipped levels: name, size, objects and description."""
    table = Table(title="Shipped levels", title_justify="left")
    for column in ("name", "size", "objects", "description"):
        table.add_column(column, overflow="fold")
    for name in shipped_level_names():
        level = resolve_level(name)
        objects = ", ".join(kind for kind in level.object_names() if kind not in ("free", "agent"))
        table.add_row(name, f"{level.width} x {level.height}", objects, level.description)
    Console().print(table)


@app.command("play")
@reports_errors
def play_command(
    level: str = typer.Argument(..., help=LEVEL_HELP),
    seed: int = typer.Option(0, help="Seed of the world's random generator."),
    slippery: Optional[float] = typer.Option(
        None, min=0.0, max=1.0, help="Probability that an action is replaced by a random one."),
) -> None:
    """Play a level yourself in an interactive terminal, one key per step.

    Arrow keys or w/a/s/d move; space waits where the level has a 'stay' action.

    r restarts the episode; q or Ctrl-C quits and prints the steps and score.

    The screen shows the whole map, the score and inventory, the step and the latest events.
    """
    loaded = resolve_level(level)
    from nace_cli.play import play_level

    play_level(loaded, seed=seed, slippery=slippery)


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)


if __name__ == "__main__":
    main()
