"""Sweeps: the evaluation behind `nace eval` over a grid of targets, settings and seeds.

A spec is a TOML file::

    [sweep]
    targets = ["food", "minigrid:MiniGrid-Empty-5x5-v0",
               { generate = "soccer", width = 24, height = 12, maps = [1, 2] }]
    seeds = [1, 2]              # or: runs = 10 (and seed = 1), as `nace eval` counts them
    timesteps = 300             # a target can have its own: { target = NAME, timesteps = N }

    [grid]                      # every combination of these; a single value is fixed
    threshold = [0.5, 0.7]
    slippery = [0.0, 0.1]

    [variants]                  # optional: named settings, each crossed with the grid
    default = {}
    no-attentional-bias = { attentional_bias = false }

A *cell* is one target under one combination of settings; it has one *run* per seed, which is
exactly run ``k`` of ``nace eval TARGET --seed SEED`` with those settings, where ``k`` is the
seed's place in ``seeds``. Settings are the agent's parameters (:class:`AgentConfig`, by
field name), ``slippery``, ``actions`` (a MiniGrid action mode) and ``paper`` (the paper's
agent, as ``--paper``).

The output is the CSV of ``nace eval --out`` with a column in front for the target, the variant
(if there are variants) and each setting of the grid, rows in the order of the cells. Beside it
``OUT.sweep.json`` keeps the spec and every finished run; both are rewritten atomically as each
run ends, so a sweep stopped in any way loses only the runs it was in the middle of, and the
same command again runs only those that are not finished (a run that failed is run again).
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import json
import re
import statistics
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

from nace_cli.agent.config import AgentConfig, checked_setting
from nace_cli.atomic import check_output, write_atomic
from nace_cli.errors import NaceError
from nace_cli.study.evaluation import (CSV_COLUMNS, OLD_CSV_COLUMNS, EvalSettings,
                                       check_target, evaluate_run, run_figure)
from nace_cli.study.pool import Task, run_tasks
from nace_cli.targets import GENERATE_PREFIX

STATE_SUFFIX = ".sweep.json"
"""The state file beside a sweep's CSV: ``results.csv`` keeps its state in
``results.csv.sweep.json``."""
STATE_FORMAT = 1
SPECIAL_SETTINGS = ("slippery", "actions", "paper")
"""Settings that are not the agent's parameters."""
TARGET_COLUMN = "target"
VARIANT_COLUMN = "variant"
GENERATE_KEYS = ("generate", "width", "height", "maps")


class SpecError(NaceError):
    """A sweep spec that cannot be run."""


@dataclass(frozen=True)
class Cell:
    """One target under one combination of settings."""

    target: str
    """The target as the spec names it (and as the CSV shows it)."""
    opens: str
    """What to open: the same, or a level file's path from the spec's folder."""
    timesteps: int
    """Environment timesteps per run."""
    variant: Optional[str]
    settings: tuple[tuple[str, Any], ...]
    """The grid's settings, in the spec's order."""
    config: AgentConfig
    slippery: Optional[float]
    actions: Optional[str] = None

    def labels(self) -> list[str]:
        """The cell's leading CSV fields."""
        return ([self.target] + ([] if self.variant is None else [self.variant])
                + [_text(value) for _, value in self.settings])


@dataclass(frozen=True)
class Sweep:
    """A parsed spec: its cells and seeds, and what identifies it."""

    path: Path
    cells: tuple[Cell, ...]
    seeds: tuple[int, ...]
    setting_names: tuple[str, ...]
    variants: bool
    digest: str
    """Identifies what the spec runs (not how it is written): a changed spec is refused
    under an existing output."""

    @property
    def columns(self) -> tuple[str, ...]:
        return ((TARGET_COLUMN,) + ((VARIANT_COLUMN,) if self.variants else ())
                + self.setting_names + CSV_COLUMNS)

    def runs(self) -> list[tuple[int, int, int]]:
        """Every run as (its id, its cell's index, its seed), cell by cell."""
        return [(index * len(self.seeds) + number, index, seed)
                for index in range(len(self.cells))
                for number, seed in enumerate(self.seeds)]

    def settings_of(self, cell: Cell, seed: int) -> EvalSettings:
        return EvalSettings(cell.opens, cell.timesteps, 1, seed, cell.config, cell.slippery,
                            cell.actions)

    @property
    def total_timesteps(self) -> int:
        """The timesteps of all its runs together."""
        return sum(cell.timesteps for cell in self.cells) * len(self.seeds)


# --- the spec ---------------------------------------------------------------------------
def load_spec(path: Path) -> Sweep:
    """Read and check a spec; anything wrong is a one-line :class:`SpecError` naming the
    file, the line and the key."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise SpecError("no such file", path) from None
    except IsADirectoryError:
        raise SpecError("is a directory, not a sweep spec", path) from None
    except OSError as error:
        raise SpecError(f"cannot read: {error.strerror or error}", path) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError("cannot read: not UTF-8 text", path) from None
    try:
        spec = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        found = re.search(r"\s*\(at line (\d+), column (\d+)\)$", message)
        if found:
            raise SpecError(f"not valid TOML: {message[:found.start()]}", path,
                            int(found.group(1)), int(found.group(2))) from None
        raise SpecError(f"not valid TOML: {message}", path) from None
    return _Checker(path, text).sweep(spec)


class _Checker:
    """Checks a parsed spec, naming the line each problem is on."""

    def __init__(self, path: Path, text: str) -> None:
        self.path = path
        self.lines = text.splitlines()

    def fail(self, message: str, table: Optional[str], key: Optional[str] = None,
             value: Optional[str] = None) -> SpecError:
        where = f"[{table}]" if key is None else key if table is None else f"{table}.{key}"
        return SpecError(f"{where}: {message}", self.path, self.line_of(table, key, value))

    def line_of(self, table: Optional[str], key: Optional[str], value: Optional[str] = None
                ) -> Optional[int]:
        """The line where ``key`` of ``[table]`` (of no table: None) is set (or, given
        ``value``, the first line from there that holds it quoted); the table's header
        without a key; None if it is written in a way this does not follow (a dotted key,
        say)."""
        current, header, found = None, None, None
        key_pattern = None if key is None else re.compile(
            r"\s*(?:\"%s\"|'%s'|%s)\s*=" % ((re.escape(key),) * 3))
        for number, line in enumerate(self.lines, start=1):
            stripped = line.strip()
            table_match = re.match(r"\[\s*([^\]\s]+)\s*\]", stripped)
            if table_match and not stripped.startswith("[["):
                current = table_match.group(1).strip("\"'")
                if current == table and header is None:
                    header = number
                continue
            if found is None and current == table and key_pattern is not None \
                    and key_pattern.match(line):
                found = number
                if value is None:
                    return found
            if found is not None and value is not None:
                if f'"{value}"' in line or f"'{value}'" in line:
                    return number
        return found or header

    def sweep(self, spec: dict) -> Sweep:
        for name, value in spec.items():
            if not isinstance(value, dict):
                raise self.fail("is outside any table: it belongs in [sweep], [grid] or "
                                "[variants]", None, name)
            if name not in ("sweep", "grid", "variants"):
                raise self.fail("not a table of a sweep spec (its tables: sweep, grid, "
                                "variants)", name)
        if "sweep" not in spec:
            raise SpecError("no [sweep] table (it names the targets, the seeds and the "
                            "timesteps)", self.path)
        head = spec["sweep"]  # every top-level value is a table, as checked above
        known = {"targets", "seeds", "runs", "seed", "timesteps"}
        for key in head:
            if key not in known:
                raise self.fail(f"unknown key (keys: {', '.join(sorted(known))})", "sweep",
                                key)
        timesteps = head.get("timesteps", 1000)
        if not _whole(timesteps) or timesteps < 1:
            raise self.fail(f"must be a whole number of at least 1, not {timesteps!r}",
                            "sweep", "timesteps")
        targets = self.targets(head, timesteps)
        seeds = self.seeds(head)
        grid = self.settings(spec.get("grid", {}), "grid",
                             listed=True)
        variants = None
        if "variants" in spec:
            variants = {}
            for name, settings in spec["variants"].items():
                if not isinstance(settings, dict):
                    raise self.fail("must be a table of settings, e.g. { threshold = 0.7 }",
                                    "variants", name)
                variants[name] = self.settings(settings, "variants", listed=False,
                                               variant=name)
            if not variants:
                raise self.fail("has no variants; give at least one, or leave it out",
                                "variants")
            for name, settings in variants.items():
                both = sorted(set(settings) & set(grid))
                if both:
                    raise self.fail(f"sets {both[0]}, which the grid sweeps too", "variants",
                                    name)
        cells = []
        names = tuple(grid)
        for target, opens, own in targets:
            for variant, fixed in (variants or {None: {}}).items():
                for values in itertools.product(*grid.values()):
                    chosen = dict(zip(names, values))
                    chosen.update(fixed)
                    cells.append(self.cell(target, opens, own, variant,
                                           tuple(zip(names, values)), chosen))
        # in the order that numbers the runs: a new order is a new spec
        canonical = {"targets": [[target, own] for target, _, own in targets],
                     "seeds": list(seeds), "grid": [[k, list(v)] for k, v in grid.items()],
                     "variants": None if variants is None else list(variants.items())}
        digest = hashlib.sha256(json.dumps(canonical, sort_keys=True).encode()).hexdigest()
        return Sweep(self.path, tuple(cells), seeds, names, variants is not None, digest[:16])

    def targets(self, head: dict, timesteps: int) -> list[tuple[str, str, int]]:
        """Each target as (its name, what to open, its timesteps)."""
        given = head.get("targets")
        if given is None:
            raise self.fail("no targets: a list of levels, level files, minigrid:ENV_ID or "
                            "{ generate = KIND, ... } tables", "sweep")
        if not isinstance(given, list) or not given:
            raise self.fail("must be a list with at least one target", "sweep", "targets")
        targets: list[tuple[str, str, int]] = []
        for entry in given:
            own = timesteps
            if isinstance(entry, dict):
                entry = dict(entry)
                own = entry.pop("timesteps", timesteps)
                if not _whole(own) or own < 1:
                    raise self.fail(f"timesteps of a target must be a whole number of at "
                                    f"least 1, not {own!r}", "sweep", "targets")
                if "target" in entry:
                    name = entry.pop("target")
                    if entry or not isinstance(name, str) or not name.strip():
                        raise self.fail("a target's table is { target = NAME, timesteps = N }"
                                        f", not {entry!r}", "sweep", "targets")
                    named = [name.strip()]
                else:
                    named = self.generated(entry)
            elif isinstance(entry, str) and entry.strip():
                named = [entry.strip()]
            else:
                raise self.fail(f"a target is a name, a {{ target = NAME, timesteps = N }} or "
                                f"a {{ generate = KIND }} table, not {entry!r}", "sweep",
                                "targets")
            for target in named:
                opens = target
                beside = self.path.parent / target
                if not target.startswith(("minigrid:", GENERATE_PREFIX)) and beside.exists() \
                        and not Path(target).is_absolute():
                    opens = str(beside)  # a level file named from the spec's folder
                if any(target == seen for seen, _, _ in targets):
                    raise self.fail(f"'{target}' is named twice", "sweep", "targets", target)
                try:
                    check_target(EvalSettings(opens))
                except NaceError as error:
                    raise self.fail(f"'{target}': {error}", "sweep", "targets",
                                    target) from None
                targets.append((target, opens, own))
        return targets

    def generated(self, entry: dict) -> list[str]:
        """``{ generate = KIND, width, height, maps = [...], COUNT = N }``: one target per map
        seed, as ``generate:KIND:...`` (``nace generate KIND --seed MAP ...``)."""
        kind = entry.get("generate")
        if not isinstance(kind, str):
            raise self.fail("a generated target needs generate = KIND, e.g. { generate = "
                            "\"soccer\", width = 24, height = 12, maps = [1, 2] }", "sweep",
                            "targets")
        maps = entry.get("maps", [1])
        if not isinstance(maps, list) or not maps or not all(_whole(m) for m in maps):
            raise self.fail(f"maps of {kind} must be a list of whole numbers (the map seeds), "
                            f"not {maps!r}", "sweep", "targets")
        options = []
        for name, value in entry.items():
            if name in ("generate", "maps"):
                continue
            if not _whole(value):
                raise self.fail(f"{name} of {kind} must be a whole number, not {value!r}",
                                "sweep", "targets")
            options.append(f"{name}={value}")
        head = f"{GENERATE_PREFIX}{kind}:" + "".join(f"{o}," for o in options)
        return [f"{head}seed={seed}" for seed in maps]

    def seeds(self, head: dict) -> tuple[int, ...]:
        if "seeds" in head:
            if "runs" in head or "seed" in head:
                raise self.fail("give seeds, or runs and seed, not both", "sweep", "seeds")
            seeds = head["seeds"]
            if not isinstance(seeds, list) or not seeds or \
                    not all(_whole(s) and s >= 0 for s in seeds):
                raise self.fail(f"must be a list of whole numbers from 0, not {seeds!r}",
                                "sweep", "seeds")
            if len(set(seeds)) != len(seeds):
                raise self.fail("names a seed twice", "sweep", "seeds")
            return tuple(seeds)
        runs, first = head.get("runs", 10), head.get("seed", 1)
        if not _whole(runs) or runs < 1:
            raise self.fail(f"must be a whole number of at least 1, not {runs!r}", "sweep",
                            "runs")
        if not _whole(first) or first < 0:
            raise self.fail(f"must be a whole number from 0, not {first!r}", "sweep", "seed")
        return tuple(range(first, first + runs))

    def settings(self, given: dict, table: str, listed: bool,
                 variant: Optional[str] = None) -> dict:
        """Checked settings; in the grid each one a list of values (a single value becomes a
        list of one)."""
        checked = {}
        for name, values in given.items():
            key = name if variant is None else variant
            canonical = name.replace("-", "_")
            if canonical in checked:
                raise self.fail(f"sets {canonical} twice", table, key)
            if listed:
                values = values if isinstance(values, list) else [values]
                if not values:
                    raise self.fail("has no values", table, key)
            for value in (values if listed else [values]):
                try:
                    checked_value = _checked(canonical, value)
                except ValueError as problem:
                    raise self.fail(str(problem), table, key) from None
                checked.setdefault(canonical, []).append(checked_value)
            if not listed:
                checked[canonical] = checked[canonical][0]
            elif len(set(map(repr, checked[canonical]))) != len(checked[canonical]):
                raise self.fail("names a value twice", table, key)
        return checked

    def cell(self, target: str, opens: str, timesteps: int, variant: Optional[str],
             shown: tuple, chosen: dict) -> Cell:
        agent = {name: value for name, value in chosen.items()
                 if name not in SPECIAL_SETTINGS}
        config = AgentConfig(**agent)
        if chosen.get("paper"):
            config = config.as_paper()
        return Cell(target, opens, timesteps, variant, shown, config, chosen.get("slippery"),
                    chosen.get("actions"))


def _checked(name: str, value: Any) -> Any:
    if name == "paper":
        if not isinstance(value, bool):
            raise ValueError(f"paper is a switch: true or false, not {value!r}")
        return value
    if name == "slippery":
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not 0 <= value <= 1:
            raise ValueError(f"slippery is a probability from 0 to 1, not {value!r}")
        return float(value)
    if name == "actions":
        from nace_cli.adapters.minigrid import ACTION_MODES
        if value not in ACTION_MODES:
            raise ValueError(f"actions is a MiniGrid action mode ({', '.join(ACTION_MODES)}), "
                             f"not {value!r}")
        return value
    try:
        return checked_setting(name, value)
    except ValueError as problem:
        if str(problem).startswith("no agent setting"):
            raise ValueError(f"{problem}, or {', '.join(SPECIAL_SETTINGS)}") from None
        raise


def _whole(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _text(value: Any) -> str:
    """A setting as a CSV field: TOML's spelling."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return ""
    return repr(value) if isinstance(value, float) else str(value)


# --- running ----------------------------------------------------------------------------
@dataclass
class RunRecord:
    """A finished run: its rows (the evaluation CSV's timestep, episode, length and reward), its
    figure and rule count; or the error it ended with."""

    rows: list[list] = field(default_factory=list)
    figure: float = 0.0
    rules: int = 0
    seconds: float = 0.0
    error: Optional[str] = None

    def to_json(self) -> dict:
        return {"rows": self.rows, "figure": self.figure, "rules": self.rules,
                "seconds": round(self.seconds, 3), "error": self.error}

    @classmethod
    def from_json(cls, data: dict) -> "RunRecord":
        return cls(data["rows"], data["figure"], data["rules"], data["seconds"],
                   data["error"])


def run_one(settings: EvalSettings, report: Callable[[int], None]) -> RunRecord:
    """A sweep's run: run 1 of ``nace eval`` with these settings (the seed its own)."""
    outcome = evaluate_run(settings, 1, report)
    rows = [[e.timestep, e.episode, e.length, round(e.reward, 6)] for e in outcome.episodes]
    return RunRecord(rows, round(run_figure(outcome), 6), outcome.rules, outcome.seconds)


@dataclass
class SweepState:
    """What is finished, by run id; saved beside the CSV."""

    sweep: Sweep
    finished: dict[int, RunRecord] = field(default_factory=dict)
    rendered: dict[int, tuple[str, str]] = field(default_factory=dict, repr=False)
    """Each finished run's JSON and CSV lines, made once: a sweep writes both files again each
    time a run ends."""

    def done(self) -> set[int]:
        return {run for run, record in self.finished.items() if record.error is None}


def state_path(out: Path) -> Path:
    return Path(str(out) + STATE_SUFFIX)


def open_state(sweep: Sweep, out: Path, restart: bool) -> SweepState:
    """The state to go on from: the one saved beside ``out`` if it is this spec's, or a new
    one. A CSV there that no sweep of this spec wrote is refused, unless ``restart`` and it
    is an evaluation or sweep CSV."""
    out = Path(out)
    check_output(out)
    state_file = state_path(out)
    check_output(state_file)
    if out.exists() and not _is_result_csv(out):
        raise SpecError("exists and is not a sweep's or an evaluation's CSV; refusing to "
                        "overwrite it", out)
    if restart:
        return SweepState(sweep)
    if not state_file.exists():
        if out.exists():
            raise SpecError(f"exists, but without {state_file.name} beside it no sweep can "
                            "go on from it; --restart to overwrite it", out)
        return SweepState(sweep)
    try:
        saved = json.loads(state_file.read_text(encoding="utf-8"))
        if saved.get("format") != STATE_FORMAT:
            raise ValueError("format")
        digest = saved["digest"]
        finished = {int(run): RunRecord.from_json(record)
                    for run, record in saved["runs"].items()}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        raise SpecError("is not the state of a sweep this version of nace wrote; "
                        "--restart to start over", state_file) from None
    if digest != sweep.digest:
        raise SpecError(f"was written by another spec than {sweep.path} (targets, seeds, "
                        "timesteps, grid or variants differ); --restart to run this one "
                        "from the start", out)
    runs = {run for run, _, _ in sweep.runs()}
    return SweepState(sweep, {run: record for run, record in finished.items() if run in runs})


def _is_result_csv(path: Path) -> bool:
    try:
        with open(path, newline="", encoding="utf-8-sig") as stream:
            header = tuple(next(csv.reader([stream.readline()]), []))
    except (OSError, UnicodeDecodeError, csv.Error):
        return False
    return header[-len(CSV_COLUMNS):] == CSV_COLUMNS or header == OLD_CSV_COLUMNS


def save(state: SweepState, out: Path) -> None:
    """The CSV, then the state, each written atomically: stopped between the two, the CSV
    holds a run that the state does not, which the next sweep runs again and writes over."""
    sweep = state.sweep
    head = json.dumps({"format": STATE_FORMAT, "spec": str(sweep.path),
                       "digest": sweep.digest})
    runs = ", ".join(f'"{run}": {_rendered(state, run)[0]}' for run in sorted(state.finished))
    text = head[:-1] + ', "runs": {' + runs + "}}"
    write_atomic(Path(out), lambda stream: _write_rows(state, stream))
    write_atomic(state_path(out), lambda stream: stream.write(text))


def _rendered(state: SweepState, run: int) -> tuple[str, str]:
    """The run's record as JSON, and its CSV lines."""
    if run not in state.rendered:
        sweep, record = state.sweep, state.finished[run]
        index, place = divmod(run, len(sweep.seeds))  # as Sweep.runs numbers them
        seed, number = sweep.seeds[place], place + 1
        lines = io.StringIO()
        if record.error is None:
            labels = sweep.cells[index].labels()
            csv.writer(lines, lineterminator="\n").writerows(
                labels + [number, seed, timestep, episode, length, repr(round(reward, 6))]
                for timestep, episode, length, reward in record.rows)
        state.rendered[run] = json.dumps(record.to_json()), lines.getvalue()
    return state.rendered[run]


def _write_rows(state: SweepState, stream) -> None:
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(state.sweep.columns)
    for run, _, _ in state.sweep.runs():
        if run in state.finished:
            stream.write(_rendered(state, run)[1])


def run_sweep(state: SweepState, out: Path, jobs: int = 1, backend: str = "local",
              address: Optional[str] = None,
              on_progress: Optional[Callable[[int, int], None]] = None,
              on_finished: Optional[Callable[[int, RunRecord], None]] = None) -> SweepState:
    """Run every run of the sweep that is not finished, saving as each ends.
    ``on_progress(run, timesteps_done)`` and ``on_finished(run, record)`` hear of them."""
    sweep = state.sweep
    todo = [(run, index, seed) for run, index, seed in sweep.runs()
            if run not in state.done()]
    tasks = [Task(run, run_one, (sweep.settings_of(sweep.cells[index], seed),))
             for run, index, seed in todo]

    def finished(run: int, record: Optional[RunRecord], error: Optional[BaseException]):
        if error is not None:
            record = RunRecord(error=f"{type(error).__name__}: {error}")
        state.finished[run] = record
        state.rendered.pop(run, None)
        save(state, out)
        if on_finished is not None:
            on_finished(run, record)
    if backend == "ray":
        from nace_cli.study.ray_backend import run_tasks_on_ray

        run_tasks_on_ray(tasks, jobs, finished, address=address)
    elif backend == "local":
        run_tasks(tasks, jobs, finished, on_progress, keep_going=True)
    else:
        raise NaceError(f"no backend '{backend}' (backends: local, ray)")
    if not tasks:
        save(state, out)  # a sweep with nothing left to run still leaves its CSV
    return state


# --- the summary ------------------------------------------------------------------------
@dataclass(frozen=True)
class CellSummary:
    cell: Cell
    mean: Optional[float]
    """Mean over the cell's finished runs of the run's figure (as `nace eval` has it)."""
    std: float
    runs: int
    """Finished runs."""
    failed: int
    rules: Optional[float]
    error: Optional[str]
    """The first error a run of the cell ended with."""


def summarise(state: SweepState) -> list[CellSummary]:
    sweep = state.sweep
    per_cell: dict[int, list[RunRecord]] = {}
    for run, index, _ in sweep.runs():
        if run in state.finished:
            per_cell.setdefault(index, []).append(state.finished[run])
    summaries = []
    for index, cell in enumerate(sweep.cells):
        records = per_cell.get(index, [])
        good = [r for r in records if r.error is None]
        failed = [r for r in records if r.error is not None]
        figures = [r.figure for r in good]
        summaries.append(CellSummary(
            cell, statistics.fmean(figures) if figures else None,
            statistics.stdev(figures) if len(figures) > 1 else 0.0, len(good), len(failed),
            statistics.fmean(r.rules for r in good) if good else None,
            failed[0].error if failed else None))
    return summaries


def summary_json(state: SweepState, seconds: float) -> dict:
    sweep = state.sweep
    cells = []
    for summary in summarise(state):
        cell = summary.cell
        cells.append({
            "target": cell.target, **({"variant": cell.variant} if sweep.variants else {}),
            "timesteps": cell.timesteps,
            "settings": {name: value for name, value in cell.settings},
            "mean": None if summary.mean is None else round(summary.mean, 4),
            "std": round(summary.std, 4), "runs": summary.runs, "failed": summary.failed,
            "rules": None if summary.rules is None else round(summary.rules, 1),
            "error": summary.error})
    return {"spec": str(sweep.path), "cells": cells, "seeds": list(sweep.seeds),
            "seconds": round(seconds, 2)}
