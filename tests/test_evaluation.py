"""`nace eval` and `nace plot`: the episodes a run records, the summary, the CSV file, parallel
runs that give the same numbers, and the errors (a missing extra included)."""

from __future__ import annotations

import builtins
import csv
import json
import statistics

import pytest
from typer.testing import CliRunner

from nace_cli.cli import app
from nace_cli.evaluation import (EvalSettings, Episode, evaluate, learning_curve, read_csv,
                                 run_figure, summarise)
from nace_cli.plotting import text_chart

needs_minigrid = pytest.mark.skipif(
    not all(__import__("importlib").util.find_spec(m) for m in ("minigrid", "gymnasium")),
    reason="needs the minigrid extra")
EMPTY = "minigrid:MiniGrid-Empty-5x5-v0"


@pytest.fixture
def nace(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name in ("FORCE_COLOR", "TTY_COMPATIBLE", "TTY_INTERACTIVE", "CLICOLOR_FORCE"):
        monkeypatch.delenv(name, raising=False)
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "120"})
    return invoke


def assert_one_line_error(result, *words: str) -> str:
    assert result.exit_code == 2, (result.exit_code, result.output, result.exception)
    assert "Traceback" not in result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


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
        episodes = outcome.episodes
        assert [e.episode for e in episodes] == list(range(1, len(episodes) + 1))
        assert sum(e.length for e in episodes) == episodes[-1].timestep <= 120
        ends = [e.timestep for e in episodes]
        assert ends == sorted(ends)
        finished = [e for e in episodes if e.finished]
        assert len(finished) >= 5 and all(0 < e.reward <= 1 for e in finished)
        assert all(e.finished for e in episodes[:-1])
        # MiniGrid's reward: 1 - 0.9 * length / max_steps (100 in the 5 x 5 room)
        for e in finished:
            assert e.reward == pytest.approx(1 - 0.9 * e.length / 100, abs=1e-6)
        assert outcome.first_success == finished[0].timestep
    summary = summarise(settings, outcomes, 1.0)
    by_hand = [statistics.fmean(e.reward for e in o.episodes if e.finished and e.timestep > 60)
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


def test_a_level_without_episode_ends_is_one_episode_cut_off_by_the_budget():
    settings = EvalSettings("food", timesteps=60, runs=1, seed=1)
    outcome, = evaluate(settings)
    episode, = outcome.episodes
    assert not episode.finished and episode.length == 60 and episode.timestep == 60
    assert run_figure(outcome) == episode.reward
    assert episode.reward >= 1 and outcome.first_success is not None


def test_a_run_that_finished_nothing_late_scores_zero():
    from nace_cli.evaluation import RunOutcome
    outcome = RunOutcome(1, 1, 100, [Episode(1, 1, 40, 1, 40, 0.9),
                                     Episode(1, 1, 100, 2, 60, 0.0, finished=False)])
    assert run_figure(outcome) == 0.0


def test_the_learning_curve_averages_runs_per_bucket():
    episodes = [Episode(1, 1, 50, 1, 50, 0.5), Episode(1, 1, 90, 2, 40, 0.7),
                Episode(2, 2, 80, 1, 80, 0.2), Episode(2, 2, 150, 2, 70, 0.8),
                Episode(2, 2, 200, 3, 50, 0.0, finished=False)]
    first, second = learning_curve(episodes, bucket=100)
    assert (first.timestep, second.timestep) == (100, 200)
    assert first.mean == pytest.approx((0.6 + 0.2) / 2) and first.runs == 2
    assert first.high - first.mean == pytest.approx(0.2)
    assert second.mean == pytest.approx(0.8) and second.runs == 1
    chart = "\n".join(text_chart({"a": [first, second]}))
    assert "*" in chart and "timesteps" in chart and "a" in chart


# --- nace eval ----------------------------------------------------------------------------


@needs_minigrid
def test_eval_writes_one_row_per_episode_and_prints_the_summary(nace, tmp_path):
    out = tmp_path / "results" / "empty.csv"
    result = nace("eval", EMPTY, "--timesteps", "100", "--runs", "2", "--seed", "3",
                  "--out", out)
    assert result.exit_code == 0, result.output
    rows = rows_of(out)
    assert list(rows[0]) == ["run", "seed", "timestep", "episode", "length", "reward",
                             "finished"]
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
    from nace_cli.evaluation import RunOutcome, write_csv
    episodes = [Episode(1, 5, 30, 1, 30, 0.73), Episode(1, 5, 50, 2, 20, 0.0, finished=False)]
    write_csv([RunOutcome(1, 5, 50, episodes)], tmp_path / "r.csv")
    assert read_csv(tmp_path / "r.csv") == episodes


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
