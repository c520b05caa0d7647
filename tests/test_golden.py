"""The agent does exactly what it did when the golden trajectories were recorded: every action
of 300 steps on every shipped level and three MiniGrid tasks, seeds 1 to 3, and the score and
rule count they end with. A change meant only to make the agent faster must pass unchanged; a
change of behaviour renews the file (`python benchmarks/golden.py --renew`) in its own commit."""

from __future__ import annotations

import importlib.util
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from nace_cli.study import golden

FILE = Path(__file__).parent / "golden" / "trajectories.json"
KEPT = golden.load(FILE)
HAS_MINIGRID = importlib.util.find_spec("minigrid") is not None
RUNNABLE = golden.cases(minigrid=HAS_MINIGRID)


@pytest.fixture(scope="module")
def found() -> dict[str, golden.Trajectory]:
    """Every case run once, on every core there is: the runs take minutes one after another."""
    with ProcessPoolExecutor(max_workers=min(4, os.cpu_count() or 1)) as pool:
        return dict(zip((case.name for case in RUNNABLE),
                        pool.map(golden.trajectory, RUNNABLE)))


def test_every_case_is_recorded():
    assert sorted(KEPT) == sorted(case.name for case in golden.cases())


@pytest.mark.parametrize("case", golden.cases(), ids=lambda case: case.name)
def test_trajectory_is_unchanged(case, found):
    if case.target.startswith("minigrid:") and not HAS_MINIGRID:
        pytest.skip("needs the minigrid extra")
    difference = KEPT[case.name].difference(found[case.name])
    assert difference is None, difference


def test_a_departure_is_told_by_its_first_step():
    kept = golden.Trajectory(("up", "left", "up"), 1, 4)
    assert kept.difference(golden.Trajectory(("up", "left", "up"), 1, 4)) is None
    assert kept.difference(golden.Trajectory(("up", "up", "up"), 1, 4)) == \
        "step 2: up instead of left"
    assert kept.difference(golden.Trajectory(("up", "left", "up"), 2, 4)) == \
        "score 2 instead of 1"
    assert golden.Trajectory.from_dict(kept.as_dict()) == kept
