"""`nace eval` and `nace plot`: the episodes a run records, the summary, the CSV file, parallel
runs that give the same numbers, and the errors (a missing extra included)."""

from __future__ import annotations

import builtins
import csv
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cli_errors import assert_one_line_error
from processes import alive as _alive, children as _children
from nace_cli.errors import NaceError
from nace_cli.study.evaluation import (EvalSettings, Episode, evaluate, learning_curve, read_csv,
                                 run_figure, summarise)
from nace_cli.study.plotting import text_chart

needs_minigrid = pytest.mark.skipif(
    not all(__import__("importlib").util.find_spec(m) for m in ("minigrid", "gymnasium")),
    reason="needs the minigrid extra")
EMPTY = "minigrid:MiniGrid-Empty-5x5-v0"






def rows_of(path) -> list[dict]:
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


# --- the library --------------------------------------------------------------------------


@needs_minigrid
def test_a_run_records_every_episode_and_the_budget_exactly():
    settings = EvalSettings(EMPTY, timesteps=120, runs=2, seed=4)
    outcomes = evaluate(settings)
    for outcome, seed in zip(outcomes, (4, 5)):
        assert outcome.seed == seed and outcome.timesteps == 120
        episodes = finished = outcome.episodes
        assert [e.episode for e in episodes] == list(range(1, len(episodes) + 1))
        assert sum(e.length for e in episodes) == episodes[-1].timestep <= 120
        ends = [e.timestep for e in episodes]
        assert ends == sorted(ends)
        assert len(finished) >= 5 and all(0 < e.reward <= 1 for e in finished)
        # MiniGrid's reward: 1 - 0.9 * length / max_steps (100 in the 5 x 5 room)
        for e in finished:
            assert e.reward == pytest.approx(1 - 0.9 * e.length / 100, abs=1e-6)
        assert outcome.first_success == finished[0].timestep
    summary = summarise(settings, outcomes, 1.0)
    by_hand = [statistics.fmean(e.reward for e in o.episodes if e.timestep > 60)
               for o in outcomes]
    assert summary.per_run == pytest.approx(by_hand)
    assert summary.mean == pytest.approx(statistics.fmean(by_hand))
    assert summary.std == pytest.approx(statistics.stdev(by_hand))
    assert summary.successes == 2 and summary.mean > 0.9


@needs_minigrid
def test_parallel_runs_give_the_same_numbers_as_one_at_a_time():
    settings = EvalSettings("minigrid:MiniGrid-DoorKey-5x5-v0", timesteps=150, runs=3, seed=7)
    alone = evaluate(settings, jobs=1)
    heard = []
    together = evaluate(settings, jobs=2, on_progress=lambda run, done: heard.append((run, done)))
    assert [o.episodes for o in alone] == [o.episodes for o in together]
    assert [o.first_success for o in alone] == [o.first_success for o in together]
    assert {(run, 150) for run in (1, 2, 3)} <= set(heard)


def test_a_level_without_episode_ends_scores_the_reward_of_the_second_half():
    settings = EvalSettings("food", timesteps=250, runs=1, seed=1)
    outcome, = evaluate(settings)
    assert not outcome.episodic
    # one row per window of 100 timesteps (the last one shorter), episode 0
    assert [(e.timestep, e.episode, e.length) for e in outcome.episodes] == \
        [(100, 0, 100), (200, 0, 100), (250, 0, 50)]
    # the figure is what the second half gained, by hand: the score after timestep 125
    env_run = _score_by_timestep("food", 250, seed=1)
    assert run_figure(outcome) == env_run[250] - env_run[125] > 0
    assert sum(e.reward for e in outcome.episodes) == env_run[250]
    assert outcome.first_success is not None


def _score_by_timestep(level: str, steps: int, seed: int) -> dict[int, int]:
    """The score of a plain run after every timestep (a level's step is one timestep)."""
    from nace_cli.agent.config import AgentConfig
    from nace_cli.runner import AgentRun
    from nace_cli.targets import new_agent, open_target
    target = open_target(level)
    stepper = AgentRun(target.env, new_agent(target, AgentConfig(), seed), seed)
    return {stepper.step().step: stepper.score for _ in range(steps)}


def test_a_run_that_finished_nothing_late_scores_zero():
    from nace_cli.study.evaluation import RunOutcome
    outcome = RunOutcome(1, 1, 100, [Episode(1, 1, 40, 1, 40, 0.9)])
    assert run_figure(outcome) == 0.0
    assert run_figure(RunOutcome(1, 1, 100, [])) == 0.0  # not even one episode


class _Scripted:
    """An environment whose every step takes ``cost`` timesteps and pays 1, ending the
    episode: to see what the evaluation counts at the end of the budget."""

    def __init__(self, cost: int) -> None:
        from nace_cli.world.env import EnvSpec
        self.cost = cost
        self.spec = EnvSpec("scripted", ("left", "right"), ("score",), (3, 3), (1, 1),
                            True, True, None)

    def _seen(self, **kw):
        from nace_cli.world.env import Observation
        return Observation(("   ", " @ ", "   "), (0, 0), (1, 1), (0,), **kw)

    def reset(self, seed=None):
        return self._seen(reward=0, episode_end=False, timesteps=0)

    def step(self, action):
        return self._seen(reward=1, episode_end=True, timesteps=self.cost, payoff=1.0)


def test_the_action_that_overruns_the_budget_counts_for_nothing(monkeypatch):
    from nace_cli import targets
    from nace_cli.study import evaluation
    for cost, expected in ((3, [3, 6, 9]), (4, [4, 8])):  # a budget of 10 timesteps
        target = targets.Target(_Scripted(cost), "scripted", episodic=True)
        monkeypatch.setattr(evaluation, "check_target", lambda settings, target=target: target)
        outcome = evaluation.evaluate_run(EvalSettings("scripted", timesteps=10, runs=1), 1)
        assert [e.timestep for e in outcome.episodes] == expected
        assert outcome.first_success == cost
    target = targets.Target(_Scripted(12), "scripted", episodic=True)
    monkeypatch.setattr(evaluation, "check_target", lambda settings: target)
    outcome = evaluation.evaluate_run(EvalSettings("scripted", timesteps=10, runs=1), 1)
    assert outcome.episodes == [] and outcome.first_success is None
    assert outcome.late_reward == 0 and outcome.agent_steps == 1


def test_the_learning_curve_averages_runs_per_bucket():
    episodes = [Episode(1, 1, 50, 1, 50, 0.5), Episode(1, 1, 90, 2, 40, 0.7),
                Episode(2, 2, 80, 1, 80, 0.2), Episode(2, 2, 150, 2, 70, 0.8)]
    first, second = learning_curve(episodes, bucket=100)
    assert (first.timestep, second.timestep) == (100, 200)
    assert first.mean == pytest.approx((0.6 + 0.2) / 2) and first.runs == 2
    # the sample standard deviation, as in the summary
    assert first.high - first.mean == pytest.approx(statistics.stdev([0.6, 0.2]))
    assert second.mean == pytest.approx(0.8) and second.runs == 1
    assert second.low == second.high == pytest.approx(0.8)


def test_the_learning_curve_of_reward_windows_sums_per_bucket_over_every_run():
    episodes = [Episode(1, 1, 100, 0, 100, 3.0), Episode(1, 1, 200, 0, 100, 5.0),
                Episode(2, 2, 100, 0, 100, 1.0), Episode(2, 2, 200, 0, 100, 0.0)]
    first, = learning_curve(episodes, bucket=200)
    assert first.timestep == 200 and first.mean == pytest.approx((8 + 1) / 2)
    assert first.runs == 2


def test_the_learning_curve_does_not_walk_empty_buckets():
    episodes = [Episode(1, 1, 100, 1, 100, 0.5), Episode(1, 1, 10 ** 11, 2, 5, 0.9)]
    points = learning_curve(episodes, bucket=100)
    assert [p.timestep for p in points] == [100, 10 ** 11]
    assert learning_curve([Episode(1, 1, 1, 1, 1, 1.0)], 100)[0].timestep == 100


def _point(timestep, mean, spread=0.0, runs=1):
    from nace_cli.study.evaluation import CurvePoint
    return CurvePoint(timestep, mean, mean - spread, mean + spread, runs)


def test_the_text_chart_scales_the_y_axis_to_the_data():
    chart = text_chart({"a": [_point(100, 0.93), _point(200, 0.95), _point(300, 0.97)]})
    rows = [line for line in chart if "|" in line]
    marks = [next(y for y, line in enumerate(rows) if len(line) > x and line[x] == "*")
             for x in (line_start(rows) + 0, line_start(rows) + 4, line_start(rows) + 8)]
    # rising curve: the later points higher up, and far apart on a scaled axis
    assert marks[0] > marks[1] > marks[2]
    assert marks[0] - marks[2] >= len(rows) - 3
    assert rows[0].split("|")[0].strip().startswith("0.97")


def line_start(rows):
    return rows[0].index("|") + 1


def test_the_text_chart_fits_the_width():
    many = [_point(100 * k, k / 500) for k in range(1, 501)]
    chart = text_chart({"a": many, "b": many[:10]}, width=60)
    assert max(len(line) for line in chart) <= 60
    assert sum(line.count("*") for line in chart) > 10
    assert max(len(line) for line in text_chart({"a": many[:5]}, width=80)) <= 80


# --- nace eval ----------------------------------------------------------------------------


@needs_minigrid
def test_eval_writes_one_row_per_episode_and_prints_the_summary(nace, tmp_path):
    out = tmp_path / "results" / "empty.csv"
    result = nace("eval", EMPTY, "--timesteps", "100", "--runs", "2", "--seed", "3",
                  "--out", out)
    assert result.exit_code == 0, result.output
    rows = rows_of(out)
    assert list(rows[0]) == ["run", "seed", "timestep", "episode", "length", "reward"]
    assert {row["run"] for row in rows} == {"1", "2"}
    assert {row["seed"] for row in rows} == {"3", "4"}
    assert not list(out.parent.glob(".*.tmp"))  # the temporary file was renamed, not left
    for word in ("reward, 2nd half", "first success", "episodes finished", "wall time",
                 str(out)):
        assert word in result.stdout


@needs_minigrid
def test_eval_with_two_jobs_writes_the_same_file(nace, tmp_path):
    for jobs in (1, 2):
        result = nace("eval", EMPTY, "--timesteps", "80", "--runs", "2", "--jobs", jobs,
                      "--out", tmp_path / f"jobs{jobs}.csv", "--json")
        assert result.exit_code == 0, result.output
    assert (tmp_path / "jobs1.csv").read_text() == (tmp_path / "jobs2.csv").read_text()


def test_eval_json_on_a_shipped_level(nace):
    result = nace("eval", "food", "--timesteps", "40", "--runs", "2", "--json")
    assert result.exit_code == 0, result.output
    figures = json.loads(result.stdout)
    assert figures["target"] == "food" and figures["runs"] == 2 and len(figures["per_run"]) == 2
    assert figures["timesteps"] == 40 and figures["episodes"] == 0


def test_eval_of_an_unknown_level_is_one_line(nace):
    assert_one_line_error(nace("eval", "no-such-level", "--runs", "1"), "no-such-level")


@needs_minigrid
def test_an_unknown_minigrid_id_is_one_line(nace):
    for command in ("eval", "run"):
        assert_one_line_error(nace(command, "minigrid:MiniGrid-Nope-v0"), "MiniGrid-Nope-v0")


@needs_minigrid
def test_an_action_mode_is_checked_and_only_for_minigrid_targets(nace):
    for command in ("eval", "run"):
        assert_one_line_error(nace(command, "food", "--actions", "moves"), "--actions",
                              "not a minigrid: target")
        assert_one_line_error(nace(command, "minigrid:MiniGrid-Empty-5x5-v0", "--actions",
                                   "fly"), "no action mode 'fly'", "moves+drop")
    result = nace("run", "minigrid:MiniGrid-Empty-5x5-v0", "--actions", "explicit",
                  "--steps", "3", "--json", "--no-save")
    assert result.exit_code == 0, result.output


def test_without_the_minigrid_extra_minigrid_targets_name_the_extra(nace, monkeypatch):
    real_import = builtins.__import__

    def without_minigrid(name, *args, **kwargs):
        if name.split(".")[0] in ("minigrid", "gymnasium"):
            raise ModuleNotFoundError(f"No module named '{name}'")
        return real_import(name, *args, **kwargs)
    monkeypatch.setattr(builtins, "__import__", without_minigrid)
    for command in ("run", "eval"):
        line = assert_one_line_error(nace(command, "minigrid:MiniGrid-Empty-5x5-v0"),
                                     "nace[minigrid]", ".[minigrid]")
        assert line.startswith("nace: error:")
    assert nace("run", "food", "--steps", "5", "--json").exit_code == 0  # the core still runs


# --- nace plot ----------------------------------------------------------------------------


def write_rows(path, rows):
    path.write_text("run,seed,timestep,episode,length,reward,finished\n"
                    + "".join(",".join(map(str, row)) + "\n" for row in rows))


def test_plot_draws_in_the_terminal_without_an_image(nace, tmp_path):
    write_rows(tmp_path / "a.csv", [(1, 1, 50, 1, 50, 0.5, 1), (1, 1, 180, 2, 130, 0.9, 1)])
    result = nace("plot", tmp_path / "a.csv")
    assert result.exit_code == 0, result.output
    assert "timesteps" in result.stdout and "* a" in result.stdout


def test_plot_without_matplotlib_falls_back_to_the_terminal(nace, tmp_path, monkeypatch):
    write_rows(tmp_path / "a.csv", [(1, 1, 50, 1, 50, 0.5, 1)])
    real_import = builtins.__import__

    def without_matplotlib(name, *args, **kwargs):
        if name.split(".")[0] == "matplotlib":
            raise ModuleNotFoundError("No module named 'matplotlib'")
        return real_import(name, *args, **kwargs)
    monkeypatch.setattr(builtins, "__import__", without_matplotlib)
    result = nace("plot", tmp_path / "a.csv", "--out", tmp_path / "curves.png")
    assert result.exit_code == 0, result.output
    assert "nace[plot]" in result.stderr and "* a" in result.stdout
    assert not (tmp_path / "curves.png").exists()


def test_plot_saves_an_image_with_matplotlib(nace, tmp_path):
    pytest.importorskip("matplotlib")
    write_rows(tmp_path / "a.csv", [(1, 1, 50, 1, 50, 0.5, 1), (2, 2, 150, 1, 150, 0.8, 1)])
    write_rows(tmp_path / "b.csv", [(1, 1, 90, 1, 90, 0.7, 1)])
    out = tmp_path / "curves.png"
    result = nace("plot", tmp_path / "a.csv", tmp_path / "b.csv", "--out", out)
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_of_a_file_that_is_not_an_evaluation_is_one_line(nace, tmp_path):
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    assert_one_line_error(nace("plot", tmp_path / "x.csv"), "x.csv", "not an evaluation CSV")
    write_rows(tmp_path / "y.csv", [(1, 1, "soon", 1, 50, 0.5, 1)])
    assert_one_line_error(nace("plot", tmp_path / "y.csv"), "y.csv:2")
    assert_one_line_error(nace("plot", tmp_path / "missing.csv"), "no such file")


def test_read_csv_reads_what_eval_writes(tmp_path):
    from nace_cli.study.evaluation import RunOutcome, write_csv
    episodes = [Episode(1, 5, 30, 1, 30, 0.73), Episode(1, 5, 50, 2, 20, 0.1234567),
                Episode(2, 6, 7, 1, 7, 0.9619999999)]
    write_csv([RunOutcome(1, 5, 50, episodes[:2]), RunOutcome(2, 6, 50, episodes[2:])],
              tmp_path / "r.csv")
    assert read_csv(tmp_path / "r.csv") == [Episode(1, 5, 30, 1, 30, 0.73),
                                            Episode(1, 5, 50, 2, 20, 0.123457),
                                            Episode(2, 6, 7, 1, 7, 0.962)]
    assert "0.123457" in (tmp_path / "r.csv").read_text()


def test_read_csv_names_line_and_column_of_a_bad_field(tmp_path):
    path = tmp_path / "x.csv"
    cases = [("1,1,soon,1,5,0.5", "x.csv:2:3: timestep 'soon' is not an integer"),
             ("1,1,0,1,5,0.5", "x.csv:2:3: timestep 0 is less than 1"),
             ("1,1,5,1,5,lots", "x.csv:2:6: reward 'lots' is not a number"),
             ("1,1,5,1,5,nan", "x.csv:2:6: reward 'nan' is not a finite number"),
             ("1,1,5,1,5", "x.csv:2: 5 fields, expected 6 (run,seed,timestep,episode,length,reward)")]
    for row, message in cases:
        path.write_text("run,seed,timestep,episode,length,reward\n" + row + "\n")
        with pytest.raises(NaceError) as caught:
            read_csv(path)
        assert str(caught.value).endswith(message), str(caught.value)
    # a byte-order mark and blank rows are fine; line numbers count the blank rows
    path.write_bytes("\ufeffrun,seed,timestep,episode,length,reward\n1,1,5,1,5,0.5\n\n"
                     "1,1,9,2,4,x\n".encode())
    with pytest.raises(NaceError, match=r"x.csv:4:6: reward 'x'"):
        read_csv(path)
    # the older format with a finished column: 0 or 1, cut-off episodes left out
    path.write_text("run,seed,timestep,episode,length,reward,finished\n"
                    "1,1,5,1,5,0.5,1\n1,1,9,2,4,0.0,0\n")
    assert read_csv(path) == [Episode(1, 1, 5, 1, 5, 0.5)]
    path.write_text("run,seed,timestep,episode,length,reward,finished\n1,1,5,1,5,0.5,yes\n")
    with pytest.raises(NaceError, match=r"x.csv:2:7: finished 'yes' is not 0 or 1"):
        read_csv(path)


# --- nace run on MiniGrid -----------------------------------------------------------------


@needs_minigrid
def test_run_on_minigrid_saves_knowledge_keyed_by_the_env_id(nace, tmp_path):
    result = nace("run", EMPTY, "--steps", "40", "--seed", "1", "--json")
    assert result.exit_code == 0, result.output
    figures = json.loads(result.stdout)
    assert figures["level"] == "MiniGrid-Empty-5x5-v0" and figures["score"] >= 2
    assert figures["inventory"] == {"carrying": 0}
    assert "goal reached" in figures["events"]
    saved = tmp_path / ".nace" / "MiniGrid-Empty-5x5-v0.json"
    assert saved.is_file()
    again = nace("run", EMPTY, "--steps", "10", "--load", saved, "--json")
    assert again.exit_code == 0, again.output
    # knowledge of a MiniGrid world is not knowledge of a level, and the other way round
    assert_one_line_error(nace("run", "food", "--load", saved), "MiniGrid-Empty-5x5-v0")


@needs_minigrid
def test_one_seed_fixes_a_slippery_minigrid_run(nace):
    outputs = [nace("eval", EMPTY, "--timesteps", "150", "--runs", "1", "--seed", "2",
                    "--slippery", "0.2", "--json") for _ in range(2)]
    assert all(o.exit_code == 0 for o in outputs), outputs[0].output
    first, second = (json.loads(o.stdout) for o in outputs)
    assert first["per_run"] == second["per_run"] and first["episodes"] == second["episodes"]
    steady = json.loads(nace("eval", EMPTY, "--timesteps", "150", "--runs", "1", "--seed", "2",
                             "--json").stdout)
    assert (steady["per_run"], steady["episodes"]) != (first["per_run"], first["episodes"])


# --- output paths, errors, interrupts -----------------------------------------------------


def test_eval_writes_nothing_to_stderr_when_all_goes_well_or_fails_early(nace, tmp_path):
    result = nace("eval", "food", "--timesteps", "20", "--runs", "1")
    assert result.exit_code == 0 and result.stderr == ""
    result = nace("eval", "no-such-level", "--runs", "1")
    assert result.exit_code == 2 and result.stderr.count("\n") == 1
    assert result.stderr.startswith("nace: error: ")


def test_a_bad_eval_out_is_refused_before_any_run(nace, tmp_path, monkeypatch):
    from nace_cli.study import evaluation
    ran = []
    monkeypatch.setattr(evaluation, "evaluate", lambda *a, **k: ran.append(1) or [])
    (tmp_path / "x.csv").write_text("run,seed,timestep,episode,length,reward\n")
    (tmp_path / "README.md").write_text("# keep me\n")
    (tmp_path / "adir").mkdir()
    line = assert_one_line_error(nace("eval", "food", "--out", "x.csv/y.csv"),
                                 "x.csv is not a directory")
    assert line == "nace: error: x.csv/y.csv: x.csv is not a directory"
    assert_one_line_error(nace("eval", "food", "--out", "adir"), "adir", "is a directory")
    assert_one_line_error(nace("eval", "food", "--out", "README.md"), "README.md",
                          "not an evaluation CSV", "refusing to overwrite")
    assert (tmp_path / "README.md").read_text() == "# keep me\n"
    assert ran == []


def test_the_summary_is_printed_even_when_writing_the_csv_fails(nace, tmp_path, monkeypatch):
    from nace_cli.study import evaluation

    def full_disk(outcomes, path):
        raise NaceError("cannot write: No space left on device", path)
    monkeypatch.setattr(evaluation, "write_csv", full_disk)
    result = nace("eval", "food", "--timesteps", "20", "--runs", "1", "--out", "r.csv",
                  "--json")
    assert_one_line_error(result, "r.csv", "No space left")
    figures = json.loads(result.stdout)
    assert figures["runs"] == 1 and figures["csv"] is None


def test_an_existing_evaluation_csv_is_overwritten(nace, tmp_path):
    (tmp_path / "old.csv").write_text("run,seed,timestep,episode,length,reward,finished\n")
    result = nace("eval", "food", "--timesteps", "120", "--runs", "1", "--out", "old.csv")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "old.csv").read_text().splitlines()[0] == \
        "run,seed,timestep,episode,length,reward"


def test_minigrid_without_an_id_is_one_line(nace):
    line = assert_one_line_error(nace("eval", "minigrid:"), "needs an environment id")
    assert "minigrid:MiniGrid-Empty-8x8-v0" in line


def test_ctrl_c_in_the_parent_stops_the_workers_and_goes_on(monkeypatch):
    import multiprocessing

    def interrupt(run, done):
        raise KeyboardInterrupt
    settings = EvalSettings("food", timesteps=100_000, runs=4, seed=1)
    with pytest.raises(KeyboardInterrupt):
        evaluate(settings, jobs=2, on_progress=interrupt)
    assert multiprocessing.active_children() == []  # stopped, not left running their runs


def test_workers_leave_ctrl_c_to_the_parent():
    from nace_cli.study.pool import _init_worker
    before = signal.getsignal(signal.SIGINT)
    try:
        _init_worker(None)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, before)


def test_eval_interrupted_exits_130_and_writes_nothing(nace, tmp_path, monkeypatch):
    from nace_cli.study import evaluation

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(evaluation, "run_evaluation", interrupted)
    result = nace("eval", "food", "--out", "r.csv")
    assert result.exit_code == 130
    assert result.stderr == "nace: interrupted; nothing written\n"
    assert not (tmp_path / "r.csv").exists()


def test_plot_out_checks_the_format_and_reports_the_real_file(nace, tmp_path):
    write_rows(tmp_path / "a.csv", [(1, 1, 50, 1, 50, 0.5, 1)])
    for bad in ("curves.xyz", "curves"):
        line = assert_one_line_error(nace("plot", tmp_path / "a.csv", "--out", bad),
                                     bad, ".png", ".svg")
        assert "unsupported image format" in line
    (tmp_path / "adir.png").mkdir()
    assert_one_line_error(nace("plot", tmp_path / "a.csv", "--out", "adir.png"),
                          "is a directory")
    assert_one_line_error(nace("plot", tmp_path / "a.csv", "--out", "a.csv/c.png"),
                          "a.csv is not a directory")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "adir.png"]


def test_plot_writes_an_svg_atomically_without_pyplot(nace, tmp_path):
    pytest.importorskip("matplotlib")
    import sys
    write_rows(tmp_path / "a.csv", [(1, 1, 50, 1, 50, 0.5, 1), (1, 1, 150, 2, 100, 0.7, 1)])
    result = nace("plot", tmp_path / "a.csv", "--out", tmp_path / "figs" / "c.svg")
    assert result.exit_code == 0, result.output
    assert result.stdout == f"curves saved to {tmp_path / 'figs' / 'c.svg'}\n"
    assert (tmp_path / "figs" / "c.svg").read_text().lstrip().startswith("<?xml")
    assert [p.name for p in (tmp_path / "figs").iterdir()] == ["c.svg"]
    assert "matplotlib.pyplot" not in sys.modules


def test_reward_windows_are_the_same_file_with_two_jobs(nace, tmp_path):
    for jobs in (1, 2):
        result = nace("eval", "food", "--timesteps", "150", "--runs", "2", "--jobs", jobs,
                      "--out", f"jobs{jobs}.csv", "--json")
        assert result.exit_code == 0, result.output
        assert json.loads(result.stdout)["episodic"] is False
    text = (tmp_path / "jobs1.csv").read_text()
    assert text == (tmp_path / "jobs2.csv").read_text()
    assert [row["timestep"] for row in rows_of(tmp_path / "jobs1.csv")] == ["100", "150"] * 2


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
@pytest.mark.parametrize("name, code", [("SIGINT", 130), ("SIGTERM", 143), ("SIGKILL", -9)])
@pytest.mark.parametrize("command", ["eval", "sweep"])
def test_the_workers_end_when_the_parent_alone_is_signalled(tmp_path, command, name, code):
    """A supervisor signals the first process alone, not its group: the workers still end."""
    if command == "eval":
        arguments = ["eval", "food-with-cat", "--runs", "4", "--jobs", "2", "--timesteps",
                     "100000", "--json"]
    else:
        (tmp_path / "long.toml").write_text(
            '[sweep]\ntargets = ["food-with-cat"]\nruns = 4\ntimesteps = 100000\n')
        arguments = ["sweep", "long.toml", "--jobs", "2", "--json"]
    parent = subprocess.Popen(
        [sys.executable, "-m", "nace_cli", *arguments], cwd=tmp_path, stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        workers = _children(parent.pid)
        while len(workers) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
            workers = _children(parent.pid)
        assert len(workers) >= 2, "the evaluation never started its workers"
        time.sleep(0.5)  # into their runs
        os.kill(parent.pid, getattr(signal, name))
        assert parent.wait(timeout=30) == code
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not [w for w in workers if _alive(w)]
    finally:
        if parent.poll() is None:
            parent.kill()
        parent.wait()
        parent.stderr.close()
