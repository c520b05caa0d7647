"""Evaluation the paper's way: independent runs from no knowledge, a budget of environment
timesteps each, every episode's reward and length recorded, and a summary over the last half of
the budget.

An episode's reward is the environment's own (MiniGrid's ``1 - 0.9 * steps / max_steps``) where
it has one, else the sum of the level's rewards in the episode. A run's figure depends on the
environment:

- where episodes end (MiniGrid, levels with an episode length or an end): the mean reward of
  the episodes that ended in the second half of the budget, 0 if none did; the episode the
  budget cuts off is not counted, nor written;
- where they never end (most shipped levels): the reward gained after timestep budget/2.

The step that would overrun the budget is not taken into account at all: neither its reward nor
its success. Spreads are sample standard deviations (n - 1), 0 for a single value, in the
summary and in the learning curve alike.
"""

from __future__ import annotations

import csv
import math
import statistics
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Optional

from nace_cli.agent.config import AgentConfig
from nace_cli.atomic import check_output, write_atomic
from nace_cli.errors import NaceError
from nace_cli.runner import AgentRun
from nace_cli.study.pool import Task, Terminated, run_tasks  # noqa: F401 (Terminated: for callers)
from nace_cli.targets import Target, new_agent, open_target

CSV_COLUMNS = ("run", "seed", "timestep", "episode", "length", "reward")
OLD_CSV_COLUMNS = CSV_COLUMNS + ("finished",)
"""The header of files written before the cut-off episode was left out; still read."""
REWARD_WINDOW = 100
"""Timesteps per CSV row of a run on a level without episode ends."""
PROGRESS_EVERY = 25
"""Timesteps between two progress reports of a run."""


@dataclass(frozen=True)
class EvalSettings:
    """Everything that decides an evaluation's numbers."""

    target: str
    """A shipped level, a level file, or ``minigrid:ENV_ID``."""
    timesteps: int = 1000
    """Environment timesteps per run."""
    runs: int = 10
    """Independent runs, each from no knowledge."""
    seed: int = 1
    """Seed of the first run; run ``k`` (from 1) uses ``seed + k - 1``, for world and agent."""
    config: AgentConfig = AgentConfig()
    slippery: Optional[float] = None
    actions: Optional[str] = None
    """A MiniGrid action mode; None: the environment's default."""


@dataclass(frozen=True)
class Episode:
    """One CSV row: an episode of a run that ended at ``timestep`` (of the run's budget).

    On a level without episode ends a row is a window of ``length`` timesteps ending at
    ``timestep`` instead (:data:`REWARD_WINDOW` of them, the last one maybe fewer), its
    ``episode`` 0 and its ``reward`` the reward gained in the window."""

    run: int
    seed: int
    timestep: int
    episode: int
    length: int
    reward: float


@dataclass
class RunOutcome:
    run: int
    seed: int
    timesteps: int
    episodes: list[Episode] = field(default_factory=list)
    episodic: bool = True
    first_success: Optional[int] = None
    """Timestep of the first positive reward."""
    late_reward: float = 0.0
    """Reward gained after timestep ``timesteps / 2``."""
    agent_steps: int = 0
    rules: int = 0
    seconds: float = 0.0


@dataclass(frozen=True)
class Summary:
    target: str
    runs: int
    timesteps: int
    seed: int
    episodic: bool
    mean: float
    """Mean over runs of the run's figure (see the module's description)."""
    std: float
    """Sample standard deviation of that figure over runs (0 for a single run)."""
    per_run: tuple[float, ...]
    first_success: Optional[float]
    """Mean timesteps to the first positive reward, over the runs that had one."""
    successes: int
    """Runs that had a positive reward at all."""
    episodes: float
    """Mean episodes finished per run (0 where episodes never end)."""
    seconds: float
    """Wall time of the whole evaluation."""

    def to_json(self) -> dict:
        """The summary as `nace eval --json` prints it, rounded for people."""
        return {
            "target": self.target, "runs": self.runs, "timesteps": self.timesteps,
            "seed": self.seed, "episodic": self.episodic,
            "mean": round(self.mean, 4), "std": round(self.std, 4),
            "per_run": [round(f, 4) for f in self.per_run],
            "first_success": None if self.first_success is None
            else round(self.first_success, 1),
            "successes": self.successes, "episodes": round(self.episodes, 2),
            "seconds": round(self.seconds, 2)}


@dataclass(frozen=True)
class Evaluation:
    outcomes: list[RunOutcome]
    summary: Summary


def run_seed(settings: EvalSettings, run: int) -> int:
    return settings.seed + run - 1


def check_target(settings: EvalSettings) -> Target:
    """Open the target once; a bad one is a one-line error before any run starts."""
    return open_target(settings.target, settings.slippery, settings.actions)


class Recording:
    """A run's timesteps as an evaluation records them, into its :class:`RunOutcome`: each
    episode that ends (or, where episodes never end, each window of :data:`REWARD_WINDOW`
    timesteps), the first success and the reward of the second half. Whatever produced the
    timesteps, the agent or a baseline, its CSV rows mean the same."""

    def __init__(self, outcome: RunOutcome) -> None:
        self.outcome = outcome
        self.done = 0
        """Timesteps of the budget used so far."""
        self.length = 0
        self.reward = 0.0
        self.windows: dict[int, float] = {}

    def add(self, timesteps: int, gained: float, episode_end: bool) -> None:
        """A step of ``timesteps`` timesteps that gained ``gained`` (and maybe ended its
        episode)."""
        outcome = self.outcome
        self.done += timesteps
        self.length += timesteps
        if gained > 0 and outcome.first_success is None:
            outcome.first_success = self.done
        self.reward += gained
        if self.done > outcome.timesteps / 2:
            outcome.late_reward += gained
        if not outcome.episodic:
            window = (self.done - 1) // REWARD_WINDOW
            self.windows[window] = self.windows.get(window, 0.0) + gained
        elif episode_end:
            outcome.episodes.append(Episode(outcome.run, outcome.seed, self.done,
                                            len(outcome.episodes) + 1, self.length,
                                            round(self.reward, 6)))
            self.length, self.reward = 0, 0.0

    def close(self) -> RunOutcome:
        """The outcome, with the windows of a run whose episodes never end written out."""
        outcome, budget = self.outcome, self.outcome.timesteps
        if not outcome.episodic:
            for window in range((budget - 1) // REWARD_WINDOW + 1):
                end = min(budget, (window + 1) * REWARD_WINDOW)
                outcome.episodes.append(Episode(outcome.run, outcome.seed, end, 0,
                                                end - window * REWARD_WINDOW,
                                                round(self.windows.get(window, 0.0), 6)))
        outcome.late_reward = round(outcome.late_reward, 6)
        return outcome


def evaluate_run(settings: EvalSettings, run: int,
                 on_progress: Optional[Callable[[int], None]] = None) -> RunOutcome:
    """One run from no knowledge; ``on_progress`` hears the timesteps done so far."""
    seed = run_seed(settings, run)
    started = time.perf_counter()
    target = check_target(settings)
    stepper = AgentRun(target.env, new_agent(target, settings.config, seed), seed)
    outcome = RunOutcome(run, seed, settings.timesteps, episodic=target.episodic)
    recording = Recording(outcome)
    budget = settings.timesteps
    reported = 0
    while recording.done < budget:
        step = stepper.step().outcome
        outcome.agent_steps += 1
        if recording.done + step.timesteps > budget:  # the action overran the budget: it
            recording.done = budget                   # counts for nothing, and ends the run
        else:
            recording.add(step.timesteps,
                          step.payoff if step.payoff is not None else step.reward,
                          step.episode_end)
        done = recording.done
        if on_progress is not None and (done - reported >= PROGRESS_EVERY or done >= budget):
            on_progress(done)
            reported = done
    recording.close()
    outcome.rules = len(stepper.agent.knowledge.rules)
    outcome.seconds = time.perf_counter() - started
    return outcome


# --- runs in other processes --------------------------------------------------------------
def evaluate_task(settings: EvalSettings, run: int,
                  report: Callable[[int], None]) -> RunOutcome:
    """:func:`evaluate_run` as a :class:`~nace_cli.study.pool.Task` calls it."""
    return evaluate_run(settings, run, report)


def evaluate(settings: EvalSettings, jobs: int = 1,
             on_progress: Optional[Callable[[int, int], None]] = None) -> list[RunOutcome]:
    """Every run of ``settings``, ``jobs`` at a time in separate processes; the numbers do not
    depend on ``jobs``. ``on_progress(run, timesteps_done)`` is called in this process.

    On Ctrl-C (a KeyboardInterrupt here), SIGINT or SIGTERM the workers are stopped and the
    interrupt goes on (:class:`~nace_cli.study.pool.Terminated` for SIGTERM)."""
    check_target(settings)  # a bad target fails here, once
    runs = range(1, settings.runs + 1)
    outcomes: dict[int, RunOutcome] = {}

    def finished(run: int, outcome: RunOutcome, error) -> None:
        outcomes[run] = outcome
        if on_progress is not None:  # its last report may still be on its way
            on_progress(run, settings.timesteps)
    run_tasks([Task(run, evaluate_task, (settings, run)) for run in runs], jobs, finished,
              on_progress)
    return [outcomes[run] for run in runs]


def run_figure(outcome: RunOutcome) -> float:
    """The run's figure: the mean reward of the episodes that ended in the second half of its
    budget (0 if none did), or, where episodes never end, the reward gained in that half."""
    if not outcome.episodic:
        return outcome.late_reward
    late = [e.reward for e in outcome.episodes if e.timestep > outcome.timesteps / 2]
    return statistics.fmean(late) if late else 0.0


def _spread(values) -> float:
    """Sample standard deviation; 0 for fewer than two values."""
    return statistics.stdev(values) if len(values) > 1 else 0.0


def summarise(settings: EvalSettings, outcomes: list[RunOutcome], seconds: float) -> Summary:
    figures = tuple(run_figure(o) for o in outcomes)
    firsts = [o.first_success for o in outcomes if o.first_success is not None]
    episodic = all(o.episodic for o in outcomes)
    return Summary(
        target=settings.target, runs=len(outcomes), timesteps=settings.timesteps,
        seed=settings.seed, episodic=episodic,
        mean=statistics.fmean(figures) if figures else 0.0, std=_spread(figures),
        per_run=figures, first_success=statistics.fmean(firsts) if firsts else None,
        successes=len(firsts),
        episodes=statistics.fmean(len(o.episodes) if o.episodic else 0 for o in outcomes)
        if outcomes else 0.0,
        seconds=seconds)


def run_evaluation(settings: EvalSettings, jobs: int = 1,
                   on_progress: Optional[Callable[[int, int], None]] = None) -> Evaluation:
    """The whole evaluation: the runs, and their summary (its wall time included)."""
    started = time.perf_counter()
    outcomes = evaluate(settings, jobs, on_progress)
    return Evaluation(outcomes, summarise(settings, outcomes, time.perf_counter() - started))


# --- CSV files ----------------------------------------------------------------------------
def check_csv_output(path: Path) -> None:
    """Refuse, before any run, a CSV path that cannot be written, or a file there that is not
    an evaluation CSV (it would be overwritten)."""
    path = Path(path)
    check_output(path)
    if path.exists():
        try:
            with open(path, newline="", encoding="utf-8-sig") as stream:
                header = next(csv.reader([stream.readline()]), [])
        except (OSError, UnicodeDecodeError):
            header = []
        if tuple(header) not in (CSV_COLUMNS, OLD_CSV_COLUMNS):
            raise NaceError("exists and is not an evaluation CSV; refusing to overwrite it",
                            path)


def write_csv(outcomes: list[RunOutcome], path: Path) -> None:
    """One row per finished episode (or reward window), written atomically."""
    def write(stream) -> None:
        writer = csv.writer(stream, lineterminator="\n")
        writer.writerow(CSV_COLUMNS)
        for outcome in outcomes:
            for e in outcome.episodes:
                writer.writerow((e.run, e.seed, e.timestep, e.episode, e.length,
                                 repr(round(e.reward, 6))))
    write_atomic(Path(path), write)


_FIELDS = (("run", 1), ("seed", 0), ("timestep", 1), ("episode", 0), ("length", 1))
"""The integer fields of a row, with their least value."""


@dataclass(frozen=True)
class Results:
    """The rows of an evaluation CSV (`nace eval --out`) or a sweep's (`nace sweep`), which
    has columns in front naming each row's target and settings."""

    labels: tuple[str, ...]
    """The names of the columns in front (none in an evaluation's CSV)."""
    rows: list[tuple[tuple[str, ...], Episode]]
    """Each row's values of those columns, and its episode."""

    def groups(self, by: Optional[list[str]] = None, where: Optional[dict[str, str]] = None,
               path: Optional[Path] = None) -> dict[tuple[tuple[str, str], ...], list[Episode]]:
        """The rows whose columns have the values ``where`` asks for, grouped by the columns
        ``by`` (by every column in front without it), as ``((column, value), ...)``. Within a
        group runs are numbered again, so that runs of different cells pooled in one group
        stay apart."""
        by = list(self.labels) if by is None else by
        for name in list(by) + list(where or ()):
            if name not in self.labels:
                columns = ", ".join(self.labels) or "none besides " + ",".join(CSV_COLUMNS)
                raise NaceError(f"has no column '{name}' to group or choose by (its columns "
                                f"in front: {columns})", path)
        chosen = [self.labels.index(name) for name in by]
        tests = [(self.labels.index(name), value) for name, value in (where or {}).items()]
        groups: dict[tuple, list[Episode]] = {}
        numbers: dict[tuple, dict[tuple, int]] = {}
        for labels, episode in self.rows:
            if any(labels[index] != value for index, value in tests):
                continue
            key = tuple((self.labels[index], labels[index]) for index in chosen)
            runs = numbers.setdefault(key, {})
            number = runs.setdefault((labels, episode.run), len(runs) + 1)
            groups.setdefault(key, []).append(replace(episode, run=number))
        for key, episodes in groups.items():
            if len({e.episode == 0 for e in episodes}) > 1:
                shown = ", ".join(f"{name}={value}" for name, value in key) or "its rows"
                raise NaceError(f"{shown}: mixes reward windows (episode 0) with episodes; "
                                "group by the target", path)
        return groups


def read_csv(path: Path) -> list[Episode]:
    """The episodes of an evaluation CSV file; a file that is not one is a one-line error
    naming the line and column."""
    results = read_results(path)
    if results.labels:
        raise NaceError(f"is a sweep's CSV (with columns {', '.join(results.labels)} in "
                        "front), not an evaluation's", path)
    return [episode for _, episode in results.rows]


def read_results(path: Path) -> Results:
    """The rows of an evaluation's or a sweep's CSV file; a file that is neither is a
    one-line error naming the line and column."""
    path = Path(path)
    if path.is_dir():
        raise NaceError("is a directory, not an evaluation CSV", path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as stream:
            return _read_rows(csv.reader(stream), path)
    except FileNotFoundError:
        raise NaceError("no such file", path) from None
    except UnicodeDecodeError:
        raise NaceError("cannot read: not UTF-8 text", path) from None
    except csv.Error as error:
        raise NaceError(f"not a CSV file ({error})", path) from None
    except OSError as error:
        raise NaceError(f"cannot read: {error.strerror or error}", path) from None


def _read_rows(reader, path: Path) -> Results:
    header = tuple(next(reader, None) or ())
    if header == OLD_CSV_COLUMNS:
        labels, columns = (), header
    elif header[-len(CSV_COLUMNS):] == CSV_COLUMNS:
        labels, columns = header[:-len(CSV_COLUMNS)], CSV_COLUMNS
    else:
        raise NaceError(f"not an evaluation CSV (its header must be {','.join(CSV_COLUMNS)}, "
                        "maybe after columns of a sweep's settings)", path, 1)
    for column, name in enumerate(labels, start=1):
        if not name.strip() or name in labels[:column - 1] or name in CSV_COLUMNS:
            raise NaceError(f"column name {name!r} is empty or taken", path, 1, column)
    rows: list[tuple[tuple[str, ...], Episode]] = []
    windows: dict[tuple[str, ...], bool] = {}
    skip = len(labels)
    for row in reader:
        line = reader.line_num
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(labels) + len(columns):
            raise NaceError(f"{len(row)} fields, expected {len(labels) + len(columns)} "
                            f"({','.join(labels + columns)})", path, line)
        values = []
        for column, (name, least) in enumerate(_FIELDS, start=skip + 1):
            text = row[column - 1].strip()
            try:
                value = int(text)
            except ValueError:
                raise NaceError(f"{name} {text!r} is not an integer", path, line,
                                column) from None
            if value < least:
                raise NaceError(f"{name} {value} is less than {least}", path, line, column)
            values.append(value)
        text = row[skip + 5].strip()
        try:
            reward = float(text)
        except ValueError:
            raise NaceError(f"reward {text!r} is not a number", path, line,
                            skip + 6) from None
        if not math.isfinite(reward):
            raise NaceError(f"reward {text!r} is not a finite number", path, line, skip + 6)
        if len(columns) == 7:
            finished = row[6].strip()
            if finished not in ("0", "1"):
                raise NaceError(f"finished {finished!r} is not 0 or 1", path, line, 7)
            if finished == "0":
                continue  # an episode the budget cut off: not part of the curves
        key = tuple(row[:skip])
        window = values[3] == 0
        if windows.setdefault(key, window) != window:
            raise NaceError("mixes reward windows (episode 0) with episodes", path, line,
                            skip + 4)
        rows.append((key, Episode(*values, reward)))
    return Results(labels, rows)


@dataclass(frozen=True)
class CurvePoint:
    timestep: int
    """End of the bucket."""
    mean: float
    low: float
    high: float
    """Mean minus and plus one (sample) standard deviation over the runs counted."""
    runs: int


def learning_curve(episodes: list[Episode], bucket: int = 100) -> list[CurvePoint]:
    """One point per ``bucket`` timesteps that has rows, over runs.

    For episodes: per run the mean reward of the episodes that ended in the bucket, then mean
    and spread over the runs that had one. For reward windows (a level without episode ends):
    per run the reward gained in the bucket, over every run."""
    if not episodes:
        return []
    windows = episodes[0].episode == 0
    runs = sorted({e.run for e in episodes})
    buckets: dict[int, dict[int, list[float]]] = {}
    for e in episodes:
        buckets.setdefault((e.timestep - 1) // bucket, {}).setdefault(e.run, []).append(e.reward)
    points = []
    for number in sorted(buckets):
        per_run = buckets[number]
        if windows:
            values = [math.fsum(per_run.get(run, ())) for run in runs]
        else:
            values = [statistics.fmean(v) for v in per_run.values()]
        mean = statistics.fmean(values)
        spread = _spread(values)
        points.append(CurvePoint((number + 1) * bucket, mean, mean - spread, mean + spread,
                                 len(values)))
    return points
