"""How `nace eval` and `nace sweep` show themselves: the progress bar while the runs go, and
the summary table."""

from __future__ import annotations

from contextlib import contextmanager
from typing import Callable, Iterator, Optional

from rich.console import Console, Group
from rich.progress import (BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn,
                           TimeElapsedColumn, TimeRemainingColumn)
from rich.table import Table
from rich.text import Text

from nace_cli.study.evaluation import EvalSettings, Summary
from nace_cli.study.sweep import CellSummary, Sweep


class RateColumn(ProgressColumn):
    """Timesteps per second, over the last half minute."""

    def render(self, task) -> Text:
        speed = task.speed
        return Text("" if speed is None else f"{speed:,.0f} timesteps/s")


@contextmanager
def progress_bar(console: Console, settings: EvalSettings,
                 disable: bool) -> Iterator[Callable[[int, int], None]]:
    """A bar over every run's timesteps; gives the ``on_progress(run, done)`` that moves it.
    Disabled, it draws nothing at all."""
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("runs {task.fields[runs]}/%d" % settings.runs), RateColumn(),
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


@contextmanager
def sweep_progress(console: Console, sweep: Sweep, done: set[int],
                   disable: bool) -> Iterator[tuple[Callable, Callable]]:
    """A bar over every run's timesteps, with the runs and cells done and the time left;
    gives ``on_progress(run, done)`` and ``on_finished(run, record)``. The runs in ``done``
    count as done from the start."""
    runs = sweep.runs()
    cell_of = {run: index for run, index, _ in runs}
    budget = {run: sweep.cells[index].timesteps for run, index, _ in runs}
    left_in_cell: dict[int, int] = {}
    for run, index, _ in runs:
        if run not in done:
            left_in_cell[index] = left_in_cell.get(index, 0) + 1
    with Progress(TextColumn("{task.description}"), BarColumn(),
                  TextColumn("runs {task.fields[runs]}/%d" % len(runs)),
                  TextColumn("cells {task.fields[cells]}/%d" % len(sweep.cells)),
                  TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn(),
                  console=console, transient=True, disable=disable) as progress:
        timesteps = {run: budget[run] if run in done else 0 for run, _, _ in runs}
        task = progress.add_task(sweep.path.name, total=sweep.total_timesteps, runs=len(done),
                                 cells=len(sweep.cells) - len(left_in_cell),
                                 completed=sum(timesteps.values()))
        ended = set(done)

        def advance(run: int, timesteps_done: int) -> None:
            timesteps[run] = timesteps_done
            progress.update(task, completed=sum(timesteps.values()))

        def finished(run: int, record) -> None:
            timesteps[run] = budget[run]
            if run not in ended:
                ended.add(run)
                index = cell_of[run]
                left_in_cell[index] -= 1
                if not left_in_cell[index]:
                    del left_in_cell[index]
            progress.update(task, completed=sum(timesteps.values()), runs=len(ended),
                            cells=len(sweep.cells) - len(left_in_cell))
        yield advance, finished


def sweep_table(sweep: Sweep, summaries: list[CellSummary], csv_path: str,
                ran: int, seconds: float) -> Group:
    """One row per cell: its settings, the mean and spread of the runs' figures, runs; under
    a title that says how many runs were run this time (``ran``), in ``seconds``."""
    budgets = {cell.timesteps for cell in sweep.cells}
    each = f" x {budgets.pop()} timesteps" if len(budgets) == 1 else ""
    title = Text(f"{sweep.path.name}: {len(sweep.cells)} cells x {len(sweep.seeds)} seeds"
                 f"{each}; {ran} runs run now, in {seconds:.1f} s; rows in {csv_path}",
                 style="italic")
    table = Table()
    table.add_column("target")
    if not each:
        table.add_column("timesteps", justify="right")
    if sweep.variants:
        table.add_column("variant")
    for name in sweep.setting_names:
        table.add_column(name, justify="right")
    table.add_column("mean", justify="right")
    table.add_column("std", justify="right")
    table.add_column("runs", justify="right")
    table.add_column("rules", justify="right")
    failures = any(s.failed for s in summaries)
    if failures:
        table.add_column("failed", justify="right", style="red")
    for summary in summaries:
        row = summary.cell.labels()
        if not each:
            row.insert(1, str(summary.cell.timesteps))
        row += ["" if summary.mean is None else f"{summary.mean:.3f}", f"{summary.std:.3f}",
                str(summary.runs), "" if summary.rules is None else f"{summary.rules:.0f}"]
        if failures:
            row.append(f"{summary.failed}: {summary.error}" if summary.failed else "")
        table.add_row(*row)
    return Group(title, table)
