"""How `nace eval` shows itself: the progress bar while the runs go, and the summary table."""

from __future__ import annotations

from contextlib import contextmanager
from typing import Callable, Iterator, Optional

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from nace_cli.study.evaluation import EvalSettings, Summary


@contextmanager
def progress_bar(console: Console, settings: EvalSettings,
                 disable: bool) -> Iterator[Callable[[int, int], None]]:
    """A bar over every run's timesteps; gives the ``on_progress(run, done)`` that moves it.
    Disabled, it draws nothing at all."""
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("runs {task.fields[runs]}/%d" % settings.runs),
                  TimeElapsedColumn(), console=console, transient=True,
                  disable=disable) as progress:
        task = progress.add_task(settings.target, total=settings.runs * settings.timesteps,
                                 runs=0)
        done = {run: 0 for run in range(1, settings.runs + 1)}

        def advance(run: int, timesteps_done: int) -> None:
            done[run] = timesteps_done
            progress.update(task, completed=sum(done.values()),
                            runs=sum(1 for d in done.values() if d >= settings.timesteps))
        yield advance


def eval_table(result: Summary, csv_path: Optional[str]) -> Table:
    table = Table(title=f"{result.target}: {result.runs} runs x {result.timesteps} timesteps",
                  title_justify="left", show_header=False)
    table.add_column("figure", style="bold")
    table.add_column("value")
    what = "mean episode reward, 2nd half" if result.episodic else "reward gained, 2nd half"
    table.add_row(what, f"{result.mean:.3f} +- {result.std:.3f} (mean +- sample std over "
                        f"runs)")
    table.add_row("per run", " ".join(f"{f:.3f}" for f in result.per_run))
    first = "never" if result.first_success is None else \
        f"{result.first_success:.0f} timesteps ({result.successes} of {result.runs} runs)"
    table.add_row("first success", first)
    table.add_row("episodes finished", f"{result.episodes:.1f} per run" if result.episodic
                  else "none (the level's episodes never end)")
    table.add_row("wall time", f"{result.seconds:.1f} s")
    if csv_path:
        table.add_row("episodes written to", csv_path)
    return table
