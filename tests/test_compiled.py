"""The agent's modules run compiled (where the install could build them) or as pure Python,
and do the same either way: the golden trajectories (tests/test_golden.py) are checked on
whichever the install gives, and some of them here again on pure Python."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path

import nace_cli

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden" / "trajectories.json"
PURE_CASES = ["food-with-cat seed 2", "soccer seed 1", "sokoban-puzzle seed 2",
              "electric-fences seed 3"]
"""Golden cases run again on pure Python: a moving cat, pushes, caution, losses."""

PURE_RUN = """
import json, sys
from pathlib import Path
import nace_cli
from nace_cli.study import golden
kept = golden.load(Path(sys.argv[1]))
cases = [case for case in golden.cases(minigrid=False) if case.name in sys.argv[2:]]
print(json.dumps({"compiled": nace_cli.compiled_modules(),
                  "files": [sys.modules[name].__file__ for name in nace_cli.COMPILED
                            if name in sys.modules],
                  "differences": {case.name: kept[case.name].difference(golden.trajectory(case))
                                  for case in cases}}))
"""


def test_pure_python_does_what_the_golden_trajectories_say():
    found = subprocess.run(
        [sys.executable, "-c", PURE_RUN, str(GOLDEN), *PURE_CASES], capture_output=True,
        text=True, check=True, env=dict(os.environ, **{nace_cli.PURE_PYTHON: "1"}))
    result = json.loads(found.stdout)
    assert result["compiled"] == []
    assert result["files"] and all(name.endswith(".py") for name in result["files"])
    assert result["differences"] == {case: None for case in PURE_CASES}


def test_a_source_edited_after_its_build_runs_as_pure_python(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv(nace_cli.PURE_PYTHON, raising=False)
    source = tmp_path / "predictor.py"
    built = tmp_path / ("predictor" + EXTENSION_SUFFIXES[0])
    source.write_text("VALUE = 1\n")
    built.write_bytes(b"not a module")
    name = "nace_cli.agent.predictor"
    os.utime(built, (1_000_000, 1_000_000))
    os.utime(source, (1_000_000 + nace_cli.STALE_AFTER / 2,) * 2)  # unpacked together
    assert nace_cli._Sources.find_spec(name, [str(tmp_path)]) is None
    os.utime(source, (1_000_000 + 60,) * 2)  # edited a minute after the build
    spec = nace_cli._Sources.find_spec(name, [str(tmp_path)])
    assert spec is not None and spec.origin == str(source)
    assert "changed after it was compiled" in capsys.readouterr().err
    assert nace_cli._Sources.find_spec("nace_cli.cli", [str(tmp_path)]) is None


def test_compiled_modules_are_the_ones_imported_as_extensions():
    for name in nace_cli.COMPILED:
        __import__(name)
    expected = [name for name in nace_cli.COMPILED
                if sys.modules[name].__file__.endswith(tuple(EXTENSION_SUFFIXES))]
    assert nace_cli.compiled_modules() == expected


def test_a_compiled_predictor_makes_its_predictions_an_extension_type():
    """Built with its ``.pxd``, the compiled predictor's ``Prediction`` is a static extension
    type, not a class made at import (a heap type) as it is in pure Python; the same fields
    either way."""
    from nace_cli.agent import predictor

    heap_type = 1 << 9  # Py_TPFLAGS_HEAPTYPE
    compiled = "nace_cli.agent.predictor" in nace_cli.compiled_modules()
    assert bool(predictor.Prediction.__flags__ & heap_type) is not compiled
    made = predictor.Prediction(b"ab", (1,), (0,), 0.5, 1, False)
    assert (made.key, made.desired, made.plain, made.allowed) == ((b"ab", (0,)), False, False,
                                                                  None)


def test_a_module_the_build_cannot_compile_stays_pure_python(tmp_path, monkeypatch, capsys):
    """No C compiler: the build says which module stays pure Python and goes on, where
    setuptools' own build would fail the install."""
    from setuptools import Distribution, Extension

    spec = importlib.util.spec_from_file_location("nace_setup", ROOT / "setup.py")
    setup_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(setup_module)  # defines the build; setup() runs only as a script
    source = tmp_path / "kernel.c"
    source.write_text("int kernel(void) { return 1; }\n")
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    monkeypatch.chdir(tmp_path)
    command = setup_module.BuildWherePossible(
        Distribution({"ext_modules": [Extension("kernel", [str(source)])]}))
    command.build_lib = str(tmp_path / "lib")
    command.build_temp = str(tmp_path / "temp")
    command.ensure_finalized()
    command.run()
    assert "kernel not compiled" in capsys.readouterr().err
    assert not list((tmp_path / "lib").glob("kernel*"))
