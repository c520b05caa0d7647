"""The ``nace`` command: parses arguments, builds a config, calls the library, renders."""

from __future__ import annotations

import contextlib
import functools
import json
import sys
import time
from pathlib import Path
from typing import Callable, Optional

import typer
from rich.console import Console
from rich.live import Live
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from nace_cli.agent import knowledge_file
from nace_cli.agent.config import AgentConfig
from nace_cli.errors import MissingExtraError, NaceError
from nace_cli.evaluation import EvalSettings, evaluate, learning_curve, read_csv, summarise, \
    write_csv
from nace_cli.plotting import save_png, text_chart
from nace_cli.run_view import RunSnapshot, plain_frame, run_frame, summary_table
from nace_cli.runner import StepReport, run, summary
from nace_cli.targets import TARGET_HELP, new_agent, open_target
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


@app.command("run")
@reports_errors
def run_command(
    level: str = typer.Argument(..., help=TARGET_HELP),
    steps: int = typer.Option(300, min=1, help="Steps to run."),
    seed: int = typer.Option(0, help="Seed of the world and the agent: same seed, same run."),
    headless: bool = typer.Option(False, "--headless",
                                  help="No map view: a progress bar, then a summary."),
    json_output: bool = typer.Option(False, "--json",
                                     help="Print exactly one JSON object at the end."),
    save: Optional[Path] = typer.Option(
        None, help="Where to save the knowledge (default: .nace/LEVEL.json)."),
    load: Optional[Path] = typer.Option(None, help="Start from saved knowledge, and go on."),
    no_save: bool = typer.Option(False, "--no-save", help="Do not save the knowledge."),
    delay: float = typer.Option(0.1, min=0.0,
                                help="Seconds to wait after drawing a step on a terminal; 0: "
                                     "as fast as it can draw."),
    horizon: int = typer.Option(AgentConfig.horizon, min=1, help="Deepest plan searched."),
    queue_bound: int = typer.Option(AgentConfig.queue_bound, min=1,
                                    help="Most states waiting in the planner's queue."),
    max_states: int = typer.Option(AgentConfig.max_states, min=1,
                                   help="Most predicted states one search visits."),
    threshold: float = typer.Option(AgentConfig.threshold, min=0.0, max=1.0,
                                    help="Truth expectation a rule needs to be used."),
    world_curiosity: bool = typer.Option(
        False, "--world-curiosity/--no-world-curiosity",
        help="Also plan toward uncertain changes the agent does not cause."),
    slippery: Optional[float] = typer.Option(
        None, min=0.0, max=1.0, help="Probability that an action is replaced by a random one."),
    rotations: Optional[bool] = typer.Option(
        None, "--rotations/--no-rotations", help="Rotated rule variants (default: the level's)."),
    action_independence: Optional[bool] = typer.Option(
        None, "--action-independence/--no-action-independence",
        help="Copies of external-change rules for every action (default: the level's)."),
    spatial_equivariance: bool = typer.Option(
        True, "--spatial-equivariance/--no-spatial-equivariance",
        help="Rules apply anywhere; off: each rule only where it was learned."),
    attentional_bias: bool = typer.Option(
        True, "--attentional-bias/--no-attentional-bias",
        help="Learn from changed or mispredicted cells only; off: from every seen cell."),
    state_tracking: bool = typer.Option(
        True, "--state-tracking/--no-state-tracking",
        help="Remember cells outside the view; off: only the current window is known."),
) -> None:
    """Let the NACE agent learn a level: observe, learn, plan, act, for --steps steps.

    What it learned is saved at the end (and on Ctrl-C) as a knowledge file.
    """
    config = AgentConfig(horizon=horizon, queue_bound=queue_bound, max_states=max_states,
                         threshold=threshold, world_curiosity=world_curiosity,
                         rotations=rotations, action_independence=action_independence,
                         spatial_equivariance=spatial_equivariance,
                         attentional_bias=attentional_bias, state_tracking=state_tracking)
    opened = open_target(level, slippery)
    saved = knowledge_file.load(load, opened.name) if load else None
    target = None if no_save else (save or load or knowledge_file.default_path(opened.name))
    if target is not None and target != load:
        knowledge_file.check_writable(target, opened.name)
    env, agent = opened.env, new_agent(opened, config, seed, saved)
    console = Console(stderr=json_output)
    if headless and not json_output:
        result = _with_progress(console, env, agent, steps, seed)
    elif json_output:
        result = run(env, agent, steps, seed)
    else:
        with _drawer(console, env, agent, delay) as draw:
            result = run(env, agent, steps, seed, draw)
    figures = summary(result, agent)
    if target is not None:
        earlier = saved.steps if saved else 0
        knowledge_file.save(knowledge_file.snapshot(opened.name, agent.knowledge,
                                                    agent.focus, config, earlier + result.steps),
                            target)
        figures["knowledge"] = str(target)
    if json_output:
        typer.echo(json.dumps(figures))
    else:
        console.print(summary_table({k: v for k, v in figures.items() if k != "knowledge"},
                                    str(target) if target else None))
    if result.interrupted:
        raise typer.Exit(130)


@contextlib.contextmanager
def _drawer(console: Console, env, agent, delay: float):
    """A step callback that draws each step: a live view on a terminal, text frames otherwise;
    the live view ends with the block, however it ends."""
    legend = {glyph: name for glyph, name in env.spec.glyph_names}
    started = time.perf_counter()

    def snapshot(report: StepReport) -> RunSnapshot:
        decision = report.decision
        elapsed = time.perf_counter() - started
        return RunSnapshot(
            level=env.spec.name, step=report.step, score=report.score,
            value_names=env.spec.value_names, values=report.observation.values,
            behaviour=decision.behaviour, plan=decision.plan,
            rules=len(agent.knowledge.rules),
            steps_per_second=report.step / elapsed if elapsed > 0 else 0.0,
            world=tuple(env.render_rows()), belief=tuple(agent.belief.rows()),
            predicted=tuple(agent.rows_of(decision.final)), legend=legend,
            events=report.observation.events)

    if not console.is_terminal:
        def draw_plain(report: StepReport) -> None:
            typer.echo(plain_frame(snapshot(report)))
        yield draw_plain
        return

    def draw_live(report: StepReport) -> None:
        live.update(run_frame(snapshot(report)), refresh=True)
        if delay:
            time.sleep(delay)
    with Live(console=console, auto_refresh=False, transient=False) as live:
        yield draw_live


def _with_progress(console: Console, env, agent, steps: int, seed: int):
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("score {task.fields[score]}"), TimeElapsedColumn(),
                  console=console, transient=True) as progress:
        task = progress.add_task(env.spec.name, total=steps, score=0)

        def advance(report: StepReport) -> None:
            progress.update(task, completed=report.step, score=report.score)
        return run(env, agent, steps, seed, advance)


@app.command("rules")
@reports_errors
def rules_command(
    path: Optional[Path] = typer.Argument(
        None, help="A knowledge file (default: the most recently saved one in .nace/)."),
    dump: bool = typer.Option(False, "--dump", help="Print the rules (the default)."),
    json_output: bool = typer.Option(False, "--json", help="Machine-readable output."),
    action: Optional[str] = typer.Option(None, help="Only rules of this action."),
    min_expectation: float = typer.Option(0.0, min=0.0, max=1.0,
                                          help="Only rules with at least this truth expectation."),
) -> None:
    """Print learned rules in the paper's notation, grouped by action, best first, each with
    its truth value (frequency, confidence) and evidence counts."""
    source = path or knowledge_file.latest()
    saved = knowledge_file.load(source)
    chosen = [(rule, evidence) for rule, evidence in saved.knowledge.rules.items()
              if (action is None or rule.action == action)
              and evidence.expectation >= min_expectation]
    chosen.sort(key=lambda item: (item[0].action, -item[1].expectation, item[0]))
    if json_output:
        typer.echo(json.dumps({
            "file": str(source), "level": saved.level, "steps": saved.steps,
            "rules": [dict(knowledge_file.rule_to_json(rule, evidence),
                           notation=rule.notation(), frequency=round(evidence.frequency, 4),
                           confidence=round(evidence.confidence, 4),
                           expectation=round(evidence.expectation, 4))
                      for rule, evidence in chosen]}))
        return
    typer.echo(f"# {len(chosen)} of {len(saved.knowledge.rules)} rules of level "
               f"'{saved.level}' after {saved.steps} steps ({source})")
    current = None
    for rule, evidence in chosen:
        if rule.action != current:
            current = rule.action
            typer.echo(f"\n## ^{current}")
        typer.echo(f"{rule.notation()} ({evidence.frequency:.2f}, {evidence.confidence:.2f}) "
                   f"w+={evidence.positive} w-={evidence.negative}")

@app.command("eval")
@reports_errors
def eval_command(
    target: str = typer.Argument(..., help=TARGET_HELP),
    timesteps: int = typer.Option(1000, min=1, help="Environment timesteps per run."),
    runs: int = typer.Option(10, min=1, help="Independent runs, each from no knowledge."),
    seed: int = typer.Option(1, help="Seed of the first run; run k uses SEED + k - 1."),
    jobs: int = typer.Option(1, min=1, help="Runs at a time, in separate processes; the "
                                            "numbers do not depend on it."),
    out: Optional[Path] = typer.Option(None, help="Write one CSV row per episode here."),
    horizon: int = typer.Option(AgentConfig.horizon, min=1, help="Deepest plan searched."),
    queue_bound: int = typer.Option(AgentConfig.queue_bound, min=1,
                                    help="Most states waiting in the planner's queue."),
    max_states: int = typer.Option(AgentConfig.max_states, min=1,
                                   help="Most predicted states one search visits."),
    threshold: float = typer.Option(AgentConfig.threshold, min=0.0, max=1.0,
                                    help="Truth expectation a rule needs to be used."),
    slippery: Optional[float] = typer.Option(
        None, min=0.0, max=1.0, help="Probability that an action is replaced by a random one."),
    json_output: bool = typer.Option(False, "--json",
                                     help="Print exactly one JSON object: the summary."),
) -> None:
    """Measure the agent the paper's way: RUNS runs from no knowledge, TIMESTEPS environment
    timesteps each (every MiniGrid turn, toggle and pick-up is one).

    The summary gives the mean and standard deviation over runs of the mean episode reward in
    the second half of the budget, the timesteps to the first success, the episodes finished
    and the wall time. An episode's reward is MiniGrid's own, or a level's reward sum.
    """
    config = AgentConfig(horizon=horizon, queue_bound=queue_bound, max_states=max_states,
                         threshold=threshold)
    settings = EvalSettings(target, timesteps, runs, seed, config, slippery)
    if out is not None and out.is_dir():
        raise NaceError("is a directory, not a CSV file", out)
    console = Console(stderr=True)
    started = time.perf_counter()
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("runs {task.fields[runs]}/%d" % runs), TimeElapsedColumn(),
                  console=console, transient=True, disable=json_output) as progress:
        task = progress.add_task(target, total=runs * timesteps, runs=0)
        done = {run: 0 for run in range(1, runs + 1)}

        def advance(run: int, timesteps_done: int) -> None:
            done[run] = timesteps_done
            progress.update(task, completed=sum(done.values()),
                            runs=sum(1 for d in done.values() if d >= timesteps))
        outcomes = evaluate(settings, jobs=jobs, on_progress=advance)
    result = summarise(settings, outcomes, time.perf_counter() - started)
    if out is not None:
        write_csv(outcomes, out)
    if json_output:
        typer.echo(json.dumps({
            "target": result.target, "runs": result.runs, "timesteps": result.timesteps,
            "seed": seed, "mean": round(result.mean, 4), "std": round(result.std, 4),
            "per_run": [round(f, 4) for f in result.per_run],
            "first_success": None if result.first_success is None
            else round(result.first_success, 1),
            "successes": result.successes, "episodes": result.episodes,
            "seconds": round(result.seconds, 2), "csv": None if out is None else str(out)}))
        return
    Console().print(eval_table(result, str(out) if out else None))


def eval_table(result, csv_path: Optional[str]) -> Table:
    table = Table(title=f"{result.target}: {result.runs} runs x {result.timesteps} timesteps",
                  title_justify="left", show_header=False)
    table.add_column("figure", style="bold")
    table.add_column("value")
    table.add_row("reward, 2nd half", f"{result.mean:.3f} +- {result.std:.3f} (mean +- std "
                                      f"over runs)")
    table.add_row("per run", " ".join(f"{f:.3f}" for f in result.per_run))
    first = "never" if result.first_success is None else \
        f"{result.first_success:.0f} timesteps ({result.successes} of {result.runs} runs)"
    table.add_row("first success", first)
    table.add_row("episodes finished", f"{result.episodes:.1f} per run")
    table.add_row("wall time", f"{result.seconds:.1f} s")
    if csv_path:
        table.add_row("episodes written to", csv_path)
    return table


@app.command("plot")
@reports_errors
def plot_command(
    files: list[Path] = typer.Argument(..., help="Evaluation CSV files (from `nace eval --out`)."),
    out: Optional[Path] = typer.Option(
        None, help="Save the curves as an image (needs the plot extra); without it, or "
                   "without matplotlib, a chart is drawn in the terminal."),
    bucket: int = typer.Option(100, min=1, help="Timesteps per point of a curve."),
) -> None:
    """Learning curves: mean episode reward per BUCKET timesteps over the runs of each file,
    with its spread (one standard deviation), one line per file."""
    curves = {}
    for path in files:
        label = path.stem
        while label in curves:
            label += "'"
        curves[label] = learning_curve(read_csv(path), bucket)
    if out is not None:
        try:
            save_png(curves, out)
        except MissingExtraError as error:
            typer.echo(f"nace: note: {error}; drawing the chart here instead", err=True)
        else:
            typer.echo(f"curves saved to {out}")
            return
    for line in text_chart(curves):
        typer.echo(line)


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)


if __name__ == "__main__":
    main()
