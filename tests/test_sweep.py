"""`nace sweep`: a grid of targets, settings and seeds through the evaluation of `nace eval`,
saved as each run ends, resumed after a stop, on a process pool or on Ray."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cli_errors import assert_one_line_error
from nace_cli.errors import NaceError
from nace_cli.study import sweep as sweep_module
from nace_cli.study.evaluation import check_target
from nace_cli.study.sweep import load_spec

SMALL = """\
[sweep]
targets = ["keys-and-doors", "minigrid:MiniGrid-Empty-5x5-v0"]
seeds = [1, 2]
timesteps = 150

[grid]
threshold = [0.5, 0.7]
"""
"""2 targets x 2 settings x 2 seeds: the sweep the issue asks both backends to agree on."""


def rows_of(path: Path) -> list[dict]:
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_a_sweeps_rows_are_those_of_nace_eval_with_its_settings_in_front(nace, tmp_path):
    write(tmp_path / "small.toml", SMALL)
    result = nace("sweep", "small.toml", "--out", "r.csv", "--jobs", "2", "--json")
    assert result.exit_code == 0, result.output
    rows = rows_of(tmp_path / "r.csv")
    assert list(rows[0]) == ["target", "threshold", "run", "seed", "timestep", "episode",
                             "length", "reward"]
    summary = json.loads(result.stdout)
    assert [(c["target"], c["settings"]["threshold"], c["runs"]) for c in summary["cells"]] == [
        ("keys-and-doors", 0.5, 2), ("keys-and-doors", 0.7, 2),
        ("minigrid:MiniGrid-Empty-5x5-v0", 0.5, 2), ("minigrid:MiniGrid-Empty-5x5-v0", 0.7, 2)]
    for target in ("keys-and-doors", "minigrid:MiniGrid-Empty-5x5-v0"):
        evaluated = nace("eval", target, "--threshold", "0.7", "--runs", "2", "--seed", "1",
                         "--timesteps", "150", "--out", "e.csv", "--json")
        assert evaluated.exit_code == 0, evaluated.output
        mine = [{k: v for k, v in row.items() if k not in ("target", "threshold")}
                for row in rows if row["target"] == target and row["threshold"] == "0.7"]
        assert mine and mine == rows_of(tmp_path / "e.csv")
        cell = next(c for c in summary["cells"]
                    if c["target"] == target and c["settings"]["threshold"] == 0.7)
        assert cell["mean"] == json.loads(evaluated.stdout)["mean"]


def test_both_backends_give_the_same_file(nace, tmp_path):
    pytest.importorskip("ray")
    write(tmp_path / "small.toml", SMALL)
    for backend in ("local", "ray"):
        result = nace("sweep", "small.toml", "--out", f"{backend}.csv", "--jobs", "2",
                      "--backend", backend, "--json")
        assert result.exit_code == 0, result.output
        assert result.stderr == ""
    local = (tmp_path / "local.csv").read_bytes()
    assert local == (tmp_path / "ray.csv").read_bytes()
    assert len(rows_of(tmp_path / "local.csv")) > 8


def _sweep_process(folder: Path, out: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "nace_cli", "sweep", "resume.toml", "--out",
                             out, "--json"], cwd=folder, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True)


def test_a_killed_sweep_goes_on_where_it_stopped_and_ends_as_if_never_stopped(tmp_path):
    write(tmp_path / "resume.toml", """\
[sweep]
targets = ["food", "electric-fences"]
seeds = [1, 2, 3]
timesteps = 200
""")
    whole = _sweep_process(tmp_path, "whole.csv")
    killed = _sweep_process(tmp_path, "killed.csv")
    state = tmp_path / "killed.csv.sweep.json"
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if state.exists() and 1 <= len(json.loads(state.read_text())["runs"]) < 6:
                break
            assert killed.poll() is None, "the sweep ended before it could be killed"
            time.sleep(0.02)
        os.kill(killed.pid, signal.SIGKILL)
        killed.wait(timeout=30)
        kept = json.loads(state.read_text())["runs"]
        assert 1 <= len(kept) < 6
        # the CSV is written before the state: it has at least the finished runs' rows
        assert {(r["target"], r["seed"]) for r in rows_of(tmp_path / "killed.csv")} >= {
            (target, str(seed)) for run in kept
            for target, seed in [(("food", "electric-fences")[int(run) // 3],
                                  int(run) % 3 + 1)]}
    finally:
        for process in (whole, killed):
            if process.poll() is None and process is killed:
                process.kill()
            process.communicate(timeout=120)
    again = _sweep_process(tmp_path, "killed.csv")
    out, err = again.communicate(timeout=120)
    assert again.returncode == 0, err
    assert json.loads(out)["cells"][0]["runs"] == 3
    assert (tmp_path / "killed.csv").read_bytes() == (tmp_path / "whole.csv").read_bytes()
    reran = json.loads(state.read_text())["runs"]
    for run, record in kept.items():  # what had finished was not run again
        assert reran[run] == record


def test_a_finished_sweep_run_again_runs_nothing(nace, tmp_path, monkeypatch):
    write(tmp_path / "s.toml", '[sweep]\ntargets = ["food"]\nseeds = [1]\ntimesteps = 50\n')
    assert nace("sweep", "s.toml").exit_code == 0
    before = (tmp_path / "s.csv").read_bytes()
    monkeypatch.setattr(sweep_module, "run_one", lambda *a, **k: pytest.fail("ran again"))
    result = nace("sweep", "s.toml", "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["cells"][0]["runs"] == 1
    assert (tmp_path / "s.csv").read_bytes() == before


def test_a_changed_spec_is_refused_under_an_existing_output_unless_restart(nace, tmp_path):
    spec = write(tmp_path / "s.toml", '[sweep]\ntargets = ["food"]\nseeds = [1]\n'
                                      'timesteps = 50\n')
    assert nace("sweep", "s.toml", "--out", "r.csv").exit_code == 0
    # the same runs written otherwise are the same spec
    write(spec, '# the same\n[sweep]\ntimesteps = 50\nseeds = [ 1 ]\ntargets = ["food"]\n')
    assert nace("sweep", "s.toml", "--out", "r.csv").exit_code == 0
    write(spec, '[sweep]\ntargets = ["food"]\nseeds = [1, 2]\ntimesteps = 50\n')
    assert_one_line_error(nace("sweep", "s.toml", "--out", "r.csv"), "r.csv",
                          "another spec", "--restart")
    # the order numbers the runs: the same runs in another order are another spec
    grid = '[sweep]\ntargets = ["food"]\nseeds = [1]\ntimesteps = 50\n[grid]\n'
    write(spec, grid + 'horizon = [5, 9]\nthreshold = [0.5, 0.6]\n')
    assert nace("sweep", "s.toml", "--out", "g.csv").exit_code == 0
    write(spec, grid + 'threshold = [0.5, 0.6]\nhorizon = [5, 9]\n')
    assert_one_line_error(nace("sweep", "s.toml", "--out", "g.csv"), "another spec")
    write(spec, grid + 'horizon = [5, 9]\nthreshold = [0.6, 0.5]\n')
    assert_one_line_error(nace("sweep", "s.toml", "--out", "g.csv"), "another spec")
    write(spec, '[sweep]\ntargets = ["food"]\nseeds = [1, 2]\ntimesteps = 50\n')
    result = nace("sweep", "s.toml", "--out", "r.csv", "--restart", "--json")
    assert result.exit_code == 0, result.output
    assert {row["seed"] for row in rows_of(tmp_path / "r.csv")} == {"1", "2"}


def test_a_file_no_sweep_wrote_is_never_overwritten(nace, tmp_path):
    write(tmp_path / "s.toml", '[sweep]\ntargets = ["food"]\nseeds = [1]\ntimesteps = 50\n')
    write(tmp_path / "notes.csv", "my,own\n1,2\n")
    for extra in ((), ("--restart",)):
        assert_one_line_error(nace("sweep", "s.toml", "--out", "notes.csv", *extra),
                              "notes.csv", "refusing to overwrite")
    assert (tmp_path / "notes.csv").read_text() == "my,own\n1,2\n"
    assert nace("eval", "food", "--runs", "1", "--timesteps", "50", "--out",
                "e.csv").exit_code == 0
    assert_one_line_error(nace("sweep", "s.toml", "--out", "e.csv"), "e.csv",
                          "e.csv.sweep.json", "--restart")
    assert nace("sweep", "s.toml", "--out", "e.csv", "--restart").exit_code == 0
    assert rows_of(tmp_path / "e.csv")[0]["target"] == "food"


def test_a_run_that_raises_is_recorded_and_the_others_go_on(nace, tmp_path, monkeypatch):
    write(tmp_path / "s.toml", '[sweep]\ntargets = ["food"]\nseeds = [1, 2, 3]\n'
                               'timesteps = 50\n')
    real = sweep_module.run_one

    def failing_on_seed_2(settings, report):
        if settings.seed == 2:
            raise RuntimeError("the disk is on fire")
        return real(settings, report)
    monkeypatch.setattr(sweep_module, "run_one", failing_on_seed_2)
    result = nace("sweep", "s.toml", "--json")
    assert result.exit_code == 1
    assert "1 of 3 runs failed" in result.stderr
    cell, = json.loads(result.stdout)["cells"]
    assert (cell["runs"], cell["failed"]) == (2, 1)
    assert cell["error"] == "RuntimeError: the disk is on fire"
    assert {row["seed"] for row in rows_of(tmp_path / "s.csv")} == {"1", "3"}
    monkeypatch.setattr(sweep_module, "run_one", real)  # the same command runs it again
    result = nace("sweep", "s.toml", "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["cells"][0]["runs"] == 3


def test_variants_generated_targets_and_fixed_settings(nace, tmp_path):
    write(tmp_path / "v.toml", """\
[sweep]
targets = [{ generate = "food", width = 10, height = 6, maps = [1, 2] }]
runs = 2
seed = 5
timesteps = 100

[grid]
slippery = 0.0
horizon = [20, 40]

[variants]
default = {}
paper = { paper = true }
""")
    result = nace("sweep", "v.toml", "--json")
    assert result.exit_code == 0, result.output
    cells = json.loads(result.stdout)["cells"]
    assert len(cells) == 2 * 2 * 2
    assert {c["target"] for c in cells} == {"generate:food:width=10,height=6,seed=1",
                                           "generate:food:width=10,height=6,seed=2"}
    rows = rows_of(tmp_path / "v.csv")
    assert list(rows[0])[:4] == ["target", "variant", "slippery", "horizon"]
    assert {(r["variant"], r["horizon"], r["seed"]) for r in rows} == {
        (v, h, s) for v in ("default", "paper") for h in ("20", "40") for s in ("5", "6")}
    assert {r["slippery"] for r in rows} == {"0.0"}
    sweep = load_spec(tmp_path / "v.toml")
    assert [c.config.keep_unchanged_plans for c in sweep.cells[:4]] == [True, True, False,
                                                                        False]


def test_a_target_can_have_its_own_timesteps(nace, tmp_path):
    write(tmp_path / "t.toml", '[sweep]\ntimesteps = 100\nseeds = [1]\ntargets = ["food", '
                               '{ target = "minigrid:MiniGrid-Empty-5x5-v0", timesteps = 60 }]\n')
    result = nace("sweep", "t.toml", "--json")
    assert result.exit_code == 0, result.output
    assert [c["timesteps"] for c in json.loads(result.stdout)["cells"]] == [100, 60]
    last = {}
    for row in rows_of(tmp_path / "t.csv"):
        last[row["target"]] = int(row["timestep"])
    assert last["food"] == 100 and last["minigrid:MiniGrid-Empty-5x5-v0"] <= 60
    assert "timesteps" in nace("sweep", "t.toml").stdout  # a column, as they differ


def test_a_level_file_is_named_from_the_specs_folder(nace, tmp_path):
    from nace_cli.world.generate import generate
    (tmp_path / "specs").mkdir()
    write(tmp_path / "specs" / "mine.level", generate("food", 10, 6, 3))
    write(tmp_path / "specs" / "s.toml", '[sweep]\ntargets = ["mine.level"]\nseeds = [1]\n'
                                         'timesteps = 60\n')
    result = nace("sweep", "specs/s.toml", "--out", "r.csv")
    assert result.exit_code == 0, result.output
    assert rows_of(tmp_path / "r.csv")[0]["target"] == "mine.level"


@pytest.mark.parametrize("spec, line, words", [
    ('[sweep\ntargets = ["food"]\n', 1, ["not valid TOML"]),
    ('targets = ["food"]\n', 1, ["targets", "outside any table", "[sweep]"]),
    ('[grid]\nhorizon = [3]\n', None, ["no [sweep] table"]),
    ('[sweep]\nseeds = [1]\n', 1, ["[sweep]", "no targets"]),
    ('[sweep]\ntargets = []\n', 2, ["sweep.targets", "at least one"]),
    ('[sweep]\ntargets = "food"\n', 2, ["sweep.targets", "must be a list"]),
    ('[sweep]\ntargets = [\n  "food",\n  "no-such-level",\n]\n', 4,
     ["sweep.targets", "'no-such-level'", "no level file or shipped level"]),
    ('[sweep]\ntargets = ["food", "food"]\n', 2, ["sweep.targets", "named twice"]),
    ('[sweep]\ntargets = ["minigrid:"]\n', 2, ["sweep.targets", "needs an environment id"]),
    ('[sweep]\ntargets = [{ width = 9 }]\n', 2, ["sweep.targets", "generate = KIND"]),
    ('[sweep]\ntargets = [{ target = "food", steps = 9 }]\n', 2,
     ["sweep.targets", "{ target = NAME, timesteps = N }"]),
    ('[sweep]\ntargets = [{ target = "food", timesteps = -1 }]\n', 2,
     ["sweep.targets", "timesteps of a target"]),
    ('[sweep]\ntargets = [{ generate = "soccer", maps = [0.5] }]\n', 2,
     ["sweep.targets", "maps of soccer"]),
    ('[sweep]\ntargets = [{ generate = "socer" }]\n', 2, ["sweep.targets", "no level kind"]),
    ('[sweep]\ntargets = [{ generate = "soccer", wings = 2 }]\n', 2,
     ["sweep.targets", "take no wings"]),
    ('[sweep]\ntargets = ["food"]\nsteps = 300\n', 3, ["sweep.steps", "unknown key"]),
    ('[sweep]\ntargets = ["food"]\ntimesteps = 0\n', 3, ["sweep.timesteps", "at least 1"]),
    ('[sweep]\ntargets = ["food"]\ntimesteps = "many"\n', 3, ["sweep.timesteps"]),
    ('[sweep]\ntargets = ["food"]\nseeds = [1, -2]\n', 3, ["sweep.seeds", "from 0"]),
    ('[sweep]\ntargets = ["food"]\nseeds = [1, 1]\n', 3, ["sweep.seeds", "twice"]),
    ('[sweep]\ntargets = ["food"]\nseeds = [1]\nruns = 3\n', 3, ["sweep.seeds", "not both"]),
    ('[sweep]\ntargets = ["food"]\nruns = 0\n', 3, ["sweep.runs", "at least 1"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nthreshhold = [0.5]\n', 4,
     ["grid.threshhold", "no agent setting", "slippery, actions, paper"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nthreshold = [0.5, 2]\n', 4,
     ["grid.threshold", "from 0 to 1"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nhorizon = [50, 0]\n', 4,
     ["grid.horizon", "at least 1"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nhorizon = [50.5]\n', 4, ["grid.horizon", "whole"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nstate_tracking = ["no"]\n', 4,
     ["grid.state_tracking", "true or false"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nslippery = [1.5]\n', 4, ["grid.slippery"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nhorizon = []\n', 4, ["grid.horizon", "no values"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nhorizon = [5, 5]\n', 4, ["grid.horizon", "twice"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nmax-states = [5]\nmax_states = [6]\n', 5,
     ["grid.max_states", "twice"]),
    ('[sweep]\ntargets = ["food"]\n[variants]\n', 3, ["[variants]", "no variants"]),
    ('[sweep]\ntargets = ["food"]\n[variants]\nfast = 3\n', 4, ["variants.fast", "table"]),
    ('[sweep]\ntargets = ["food"]\n[variants]\nodd = { paper = 1 }\n', 4,
     ["variants.odd", "paper is a switch"]),
    ('[sweep]\ntargets = ["food"]\n[grid]\nhorizon = [5]\n[variants]\nx = { horizon = 9 }\n', 6,
     ["variants.x", "the grid sweeps too"]),
    ('[sweep]\ntargets = ["food"]\n[extra]\n', 3, ["[extra]", "not a table of a sweep spec"]),
])
def test_a_bad_spec_is_one_line_naming_file_line_and_key(nace, tmp_path, spec, line, words):
    write(tmp_path / "bad.toml", spec)
    where = "bad.toml" if line is None else f"bad.toml:{line}"
    error = assert_one_line_error(nace("sweep", "bad.toml"), where + ":", *words)
    assert error.startswith(f"nace: error: {where}:"), error
    assert not (tmp_path / "bad.csv").exists()


@pytest.mark.parametrize("arguments, words", [
    (["missing.toml"], ["missing.toml", "no such file"]),
    (["."], ["is a directory"]),
    (["ok.toml", "--backend", "slurm"], ["no backend 'slurm'", "local, ray"]),
    (["ok.toml", "--address", "ray://x:1"], ["--address", "--backend ray"]),
    (["ok.toml", "--out", "ok.toml/r.csv"], ["ok.toml is not a directory"]),
])
def test_bad_arguments_are_one_line(nace, tmp_path, arguments, words):
    write(tmp_path / "ok.toml", '[sweep]\ntargets = ["food"]\nseeds = [1]\ntimesteps = 20\n')
    assert_one_line_error(nace("sweep", *arguments), *words)


def test_without_ray_the_ray_backend_is_one_line_naming_the_extra(nace, tmp_path, monkeypatch):
    write(tmp_path / "ok.toml", '[sweep]\ntargets = ["food"]\nseeds = [1]\ntimesteps = 20\n')
    monkeypatch.setitem(sys.modules, "ray", None)  # as if it were not installed
    assert_one_line_error(nace("sweep", "ok.toml", "--backend", "ray"), "'ray' extra",
                          'pip install "nace[ray]"')
    assert not (tmp_path / "ok.csv").exists()


def test_plot_draws_a_curve_per_value_of_a_setting(nace, tmp_path):
    write(tmp_path / "p.toml", """\
[sweep]
targets = ["food", "minigrid:MiniGrid-Empty-5x5-v0"]
seeds = [1, 2]
timesteps = 300

[grid]
horizon = [2, 40]
""")
    assert nace("sweep", "p.toml").exit_code == 0
    by_cell = nace("plot", "p.csv")
    assert by_cell.exit_code == 0, by_cell.output
    for label in ("target=food horizon=2", "target=food horizon=40",
                  "target=minigrid:MiniGrid-Empty-5x5-v0 horizon=40"):
        assert label in by_cell.stdout
    chosen = nace("plot", "p.csv", "--by", "horizon", "--where", "target=food")
    assert chosen.exit_code == 0, chosen.output
    legend = [line.strip() for line in chosen.stdout.splitlines() if "horizon=" in line]
    assert [line.split(" ", 1)[1] for line in legend] == ["horizon=2", "horizon=40"]
    # rewards of levels and of MiniGrid episodes are not one curve
    assert_one_line_error(nace("plot", "p.csv", "--by", "horizon"), "p.csv",
                          "mixes reward windows", "group by the target")
    assert_one_line_error(nace("plot", "p.csv", "--by", "seeds"), "p.csv",
                          "no column 'seeds'", "target, horizon")
    assert_one_line_error(nace("plot", "p.csv", "--where", "target=pong"), "p.csv", "no rows")


def test_the_pooled_curve_counts_every_run_of_the_pooled_cells(tmp_path):
    from nace_cli.study.evaluation import learning_curve, read_results
    write(tmp_path / "s.csv", "target,horizon,run,seed,timestep,episode,length,reward\n"
                              "a,2,1,1,100,0,100,1.0\n"
                              "a,40,1,1,100,0,100,3.0\n"
                              "b,2,1,1,100,0,100,5.0\n")
    groups = read_results(tmp_path / "s.csv").groups(["horizon"])
    point, = learning_curve(groups[(("horizon", "2"),)], 100)
    assert (point.runs, point.mean) == (2, 3.0)  # runs 1 of a and of b, kept apart


def test_the_shipped_specs_are_sound():
    folder = Path(__file__).resolve().parent.parent / "benchmarks" / "sweeps"
    specs = sorted(folder.glob("*.toml"))
    assert {p.stem for p in specs} >= {"ablations", "noise", "horizon"}
    for path in specs:
        sweep = load_spec(path)
        assert len(sweep.cells) >= 4 and len(sweep.seeds) == 10, path
    ablations = load_spec(folder / "ablations.toml")
    switched = {cell.variant: cell.config for cell in ablations.cells}
    assert not switched["no-attentional-bias"].attentional_bias
    assert switched["default"].attentional_bias and switched["default"].state_tracking


def _ray_processes() -> set[int]:
    """Processes of a Ray: its workers and its own servers (from /proc)."""
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                command = (entry / "cmdline").read_bytes().replace(b"\0", b" ")
            except OSError:
                continue
            if command.startswith((b"ray::", b"/")) and (b"ray::" in command
                                                         or b"raylet" in command
                                                         or b"gcs_server" in command):
                found.add(int(entry.name))
    return found


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_sigterm_stops_a_sweep_on_its_own_ray_and_that_ray(tmp_path):
    pytest.importorskip("ray")
    from processes import alive
    write(tmp_path / "long.toml", '[sweep]\ntargets = ["food-with-cat"]\nruns = 4\n'
                                  'timesteps = 100000\n')
    before = _ray_processes()
    parent = subprocess.Popen([sys.executable, "-m", "nace_cli", "sweep", "long.toml",
                               "--backend", "ray", "--jobs", "2"], cwd=tmp_path,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              start_new_session=True)
    try:
        deadline = time.monotonic() + 90
        started = set()
        while time.monotonic() < deadline and len(started) < 2:
            started = {pid for pid in _ray_processes() - before
                       if b"_call" in Path(f"/proc/{pid}/cmdline").read_bytes()}
            time.sleep(0.2)
        assert len(started) >= 2, "the sweep's Ray never started its runs"
        ray = _ray_processes() - before
        os.kill(parent.pid, signal.SIGTERM)
        assert parent.wait(timeout=60) == 143
        assert "terminated" in parent.stderr.read().decode()
        deadline = time.monotonic() + 30
        while any(alive(pid) for pid in ray) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not [pid for pid in ray if alive(pid)]
    finally:
        if parent.poll() is None:
            parent.kill()
        parent.wait()
        parent.stderr.close()


def test_a_generated_target_names_its_options(nace):
    result = nace("eval", "generate:food:width=10,height=6,seed=2", "--runs", "1",
                  "--timesteps", "40", "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["target"] == "generate:food:width=10,height=6,seed=2"
    for bad, words in (("generate:food:width=ten", ["'width=ten'", "NAME=WHOLE_NUMBER"]),
                       ("generate:food:kind=2", ["the kind comes first"]),
                       ("generate:food:wings=2", ["take no wings"]),
                       ("generate:fod", ["no level kind 'fod'"])):
        assert_one_line_error(nace("eval", bad, "--runs", "1"), *words)


def test_a_sweep_crosses_minigrid_action_modes_and_refuses_one_that_is_not(tmp_path):
    pytest.importorskip("minigrid")
    spec = tmp_path / "modes.toml"
    spec.write_text('[sweep]\ntargets = ["minigrid:MiniGrid-KeyCorridorS3R1-v0"]\n'
                    'seeds = [1]\ntimesteps = 20\n[grid]\nactions = ["moves", "moves+drop"]\n')
    sweep = load_spec(spec)
    assert [cell.actions for cell in sweep.cells] == ["moves", "moves+drop"]
    assert check_target(sweep.settings_of(sweep.cells[1], 1)).env.spec.actions[-1] == \
        "drop-down"
    spec.write_text('[sweep]\ntargets = ["food"]\n[grid]\nactions = ["fly"]\n')
    with pytest.raises(NaceError, match="actions is a MiniGrid action mode"):
        load_spec(spec)
