"""Evaluation the paper's way: independent runs from no knowledge, a budget of environment
timesteps each, every episode's reward and length recorded, and a summary over the last half of
the budget.

An episode's reward is the environment's own (MiniGrid's ``1 - 0.9 * steps / max_steps``) where
it has one, else the sum of the level's rewards in the episode. A run's figure is the mean
reward of the episodes that ended in the second half of its budget (0 if none did); a run that
finished no episode at all (a level without episode ends) is one episode, cut off by the budget.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import queue as queues
import statistics
import tempfile
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing import Manager
from pathlib import Path
from typing import Callable, Optional

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.errors import NaceError
from nace_cli.targets import open_target

CSV_COLUMNS = ("run", "seed", "timestep", "episode", "length", "reward", "finished")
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


@dataclass(frozen=True)
class Episode:
    """One CSV row: an episode of a run, ended at ``timestep`` (of the run's budget)."""

    run: int
    seed: int
    timestep: int
    episode: int
    length: int
    reward: float
    finished: bool = True
    """False for the episode that the end of the budget cut off."""


@dataclass
class RunOutcome:
    run: int
    seed: int
    timesteps: int
    episodes: list[Episode] = field(default_factory=list)
    first_success: Optional[int] = None
    """Timestep of the first positive reward."""
    agent_steps: int = 0
    rules: int = 0
    seconds: float = 0.0


@dataclass(frozen=True)
class Summary:
    target: str
    runs: int
    timesteps: int
    mean: float
    """Mean over runs of the run's mean episode reward in the second half of the budget."""
    std: float
    """Standard deviation of that figure over runs (0 for a single run)."""
    per_run: tuple[float, ...]
    first_success: Optional[float]
    """Mean timesteps to the first positive reward, over the runs that had one."""
    successes: int
    """Runs that had a positive reward at all."""
    episodes: float
    """Mean episodes finished per run."""
    seconds: float
    """Wall time of the whole evaluation."""


def run_seed(settings: EvalSettings, run: int) -> int:
    return settings.seed + run - 1


def evaluate_run(settings: EvalSettings, run: int,
                 on_progress: Optional[Callable[[int], None]] = None) -> RunOutcome:
    """One run from no knowledge; ``on_progress`` hears the timesteps done so far."""
    seed = run_seed(settings, run)
    env = open_target(settings.target, settings.slippery).env
    agent = NaceAgent(env.spec, settings.config, seed=seed)
    outcome = RunOutcome(run, seed, settings.timesteps)
    started = time.perf_counter()
    budget = settings.timesteps
    agent.start(env.reset(seed))
    done = length = 0
    reward = 0.0
    reported = 0
    while done < budget:
        observation = env.step(agent.decide().action)
        agent.learn(observation)
        outcome.agent_steps += 1
        took = min(observation.timesteps, budget - done)  # an action that overran the budget
        done += took                                      # ends the run with it
        length += took
        gained = observation.payoff if observation.payoff is not None else observation.reward
        if gained > 0 and outcome.first_success is None:
            outcome.first_success = done
        reward += gained
        if observation.episode_end and took == observation.timesteps:
            outcome.episodes.append(Episode(run, seed, done, len(outcome.episodes) + 1, length,
                                            round(reward, 6)))
            length, reward = 0, 0.0
            agent.start(env.reset())
        if on_progress is not None and (done - reported >= PROGRESS_EVERY or done >= budget):
            on_progress(done)
            reported = done
    if length:
        outcome.episodes.append(Episode(run, seed, done, len(outcome.episodes) + 1, length,
                                        round(reward, 6), finished=False))
    outcome.rules = len(agent.knowledge.rules)
    outcome.seconds = time.perf_counter() - started
    return outcome


def _run_in_worker(settings: EvalSettings, run: int, progress) -> RunOutcome:
    return evaluate_run(settings, run, lambda done: progress.put((run, done)))


def evaluate(settings: EvalSettings, jobs: int = 1,
             on_progress: Optional[Callable[[int, int], None]] = None) -> list[RunOutcome]:
    """Every run of ``settings``, ``jobs`` at a time in separate processes; the numbers do not
    depend on ``jobs``. ``on_progress(run, timesteps_done)`` is called in this process."""
    open_target(settings.target, settings.slippery)  # a bad target fails here, once
    runs = range(1, settings.runs + 1)
    if jobs <= 1 or settings.runs == 1:
        return [evaluate_run(settings, run,
                             None if on_progress is None else
                             (lambda done, run=run: on_progress(run, done)))
                for run in runs]
    outcomes: dict[int, RunOutcome] = {}
    with Manager() as manager, ProcessPoolExecutor(max_workers=jobs) as pool:
        progress = manager.Queue()
        pending = {pool.submit(_run_in_worker, settings, run, progress) for run in runs}
        while pending:
            finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            _drain(progress, on_progress)
            for future in finished:
                outcome = future.result()
                outcomes[outcome.run] = outcome
        _drain(progress, on_progress)
    return [outcomes[run] for run in runs]


def _drain(progress, on_progress) -> None:
    while True:
        try:
            run, done = progress.get_nowait()
        except queues.Empty:
            return
        if on_progress is not None:
            on_progress(run, done)


def run_figure(outcome: RunOutcome) -> float:
    """The run's mean episode reward over the second half of its budget."""
    finished = [e for e in outcome.episodes if e.finished]
    if not finished:
        return float(sum(e.reward for e in outcome.episodes))
    late = [e.reward for e in finished if e.timestep > outcome.timesteps / 2]
    return statistics.fmean(late) if late else 0.0


def summarise(settings: EvalSettings, outcomes: list[RunOutcome], seconds: float) -> Summary:
    figures = tuple(run_figure(o) for o in outcomes)
    firsts = [o.first_success for o in outcomes if o.first_success is not None]
    return Summary(
        target=settings.target, runs=len(outcomes), timesteps=settings.timesteps,
        mean=statistics.fmean(figures) if figures else 0.0,
        std=statistics.stdev(figures) if len(figures) > 1 else 0.0,
        per_run=figures, first_success=statistics.fmean(firsts) if firsts else None,
        successes=len(firsts),
        episodes=statistics.fmean(sum(e.finished for e in o.episodes) for o in outcomes)
        if outcomes else 0.0,
        seconds=seconds)


# --- CSV files ----------------------------------------------------------------------------
def write_csv(outcomes: list[RunOutcome], path: Path) -> None:
    """One row per episode, written to a temporary file beside ``path`` and renamed onto it,
    so that a reader never sees half a file."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as error:
        raise NaceError(f"cannot write: {error.strerror}", path) from None
    try:
        with os.fdopen(handle, "w", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            writer.writerow(CSV_COLUMNS)
            for outcome in outcomes:
                for e in outcome.episodes:
                    writer.writerow((e.run, e.seed, e.timestep, e.episode, e.length,
                                     f"{e.reward:.6g}", int(e.finished)))
        os.replace(temporary, path)
    except OSError as error:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise NaceError(f"cannot write: {error.strerror}", path) from None


def read_csv(path: Path) -> list[Episode]:
    """The episodes of an evaluation CSV file; a file that is not one is a one-line error."""
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8") as stream:
            rows = list(csv.reader(stream))
    except FileNotFoundError:
        raise NaceError("no such file", path) from None
    except (OSError, UnicodeDecodeError) as error:
        raise NaceError(f"cannot read: {getattr(error, 'strerror', None) or error}",
                        path) from None
    if not rows or tuple(rows[0][:6]) != CSV_COLUMNS[:6]:
        raise NaceError(f"not an evaluation CSV (its header must start "
                        f"{','.join(CSV_COLUMNS[:6])})", path, 1)
    episodes = []
    for number, row in enumerate(rows[1:], start=2):
        try:
            run, seed, timestep, episode, length = (int(v) for v in row[:5])
            reward = float(row[5])
            finished = row[6] != "0" if len(row) > 6 else True
        except (ValueError, IndexError):
            raise NaceError("a row that is not run,seed,timestep,episode,length,reward",
                            path, number) from None
        if not math.isfinite(reward):
            raise NaceError("reward is not a finite number", path, number)
        episodes.append(Episode(run, seed, timestep, episode, length, reward, finished))
    return episodes


@dataclass(frozen=True)
class CurvePoint:
    timestep: int
    """End of the bucket."""
    mean: float
    low: float
    high: float
    """Mean minus and plus one standard deviation over the runs that finished an episode in
    the bucket."""
    runs: int


def learning_curve(episodes: list[Episode], bucket: int = 100) -> list[CurvePoint]:
    """Mean episode reward per ``bucket`` timesteps, over runs: per run the mean of the
    episodes that ended in the bucket, then mean and spread over the runs that had one."""
    finished = [e for e in episodes if e.finished]
    if not finished:
        return []
    end = max(e.timestep for e in finished)
    points = []
    for stop in range(bucket, end + bucket, bucket):
        per_run: dict[int, list[float]] = {}
        for e in finished:
            if stop - bucket < e.timestep <= stop:
                per_run.setdefault(e.run, []).append(e.reward)
        if not per_run:
            continue
        means = [statistics.fmean(v) for v in per_run.values()]
        mean = statistics.fmean(means)
        spread = statistics.pstdev(means) if len(means) > 1 else 0.0
        points.append(CurvePoint(stop, mean, mean - spread, mean + spread, len(means)))
    return points
