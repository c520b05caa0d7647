"""How fast the agent runs: steps per second and the slowest step on every shipped level, for
the code here and, with --against, for a git revision, side by side in one run.

    python benchmarks/speed.py                        # this tree, seeds 1-5, 300 steps
    python benchmarks/speed.py --against HEAD~3       # and that revision, in a worktree
    python benchmarks/speed.py --levels food soccer --seeds 1 2 3

Figures are the median over seeds of each run's steps per second (two runs at a time by
default, as on the 2-core machine the targets are set for), and the slowest single step over
all seeds. The agent's time is measured by the run itself (`RunResult.seconds`): deciding,
learning and the world's step, not starting Python.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LEVELS = ["food", "keys-and-doors", "pong", "egg-delivery", "soccer", "electric-fences",
          "sokoban-puzzle", "cup-on-table", "food-with-cat", "orchard", "sokoban", "maze"]


def one_run(job: tuple[str, int, int]) -> tuple[str, int, float, float]:
    from nace_cli.agent.agent import NaceAgent
    from nace_cli.agent.config import AgentConfig
    from nace_cli.runner import run
    from nace_cli.world.level import resolve_level
    from nace_cli.world.simulator import GridWorld

    level, seed, steps = job
    env = GridWorld(resolve_level(level))
    result = run(env, NaceAgent(env.spec, AgentConfig(), seed=seed), steps, seed)
    return level, seed, result.steps / result.seconds, result.slowest_step


def measure(levels: list[str], seeds: list[int], steps: int, jobs: int) -> dict:
    """``{level: [median steps per second, slowest step in seconds]}``."""
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        runs = list(pool.map(one_run, [(lv, s, steps) for lv in levels for s in seeds]))
    return {level: [statistics.median(r[2] for r in runs if r[0] == level),
                    max(r[3] for r in runs if r[0] == level)] for level in levels}


def measure_revision(revision: str, argv: list[str]) -> dict:
    """The same measurement for ``revision``, checked out in a temporary worktree and imported
    from there by a child process running this script."""
    with tempfile.TemporaryDirectory(prefix="nace-speed-") as folder:
        tree = Path(folder) / "tree"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet",
                        str(tree), revision], check=True)
        try:
            env = dict(os.environ, PYTHONPATH=str(tree))
            out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--json",
                                  *argv], env=env, check=True, capture_output=True,
                                 text=True, cwd=folder).stdout
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(tree)], check=False)
    return json.loads(out)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", default=LEVELS)
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--against", metavar="REVISION",
                        help="also measure this git revision (e.g. HEAD~3, main)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args(argv)
    shared = ["--levels", *args.levels, "--seeds", *map(str, args.seeds),
              "--steps", str(args.steps), "--jobs", str(args.jobs)]
    before = measure_revision(args.against, shared) if args.against else None
    import nace_cli

    after = measure(args.levels, args.seeds, args.steps, args.jobs)
    if args.json:
        print(json.dumps(after))
        return 0
    print(f"{args.steps} steps, seeds {' '.join(map(str, args.seeds))}, {args.jobs} at a time;"
          f" median steps/s over seeds, slowest step over all (code in "
          f"{Path(nace_cli.__file__).parent.parent})")
    if before is None:
        print(f"{'level':16} {'steps/s':>9} {'max step s':>10}")
        for level, (rate, slowest) in after.items():
            print(f"{level:16} {rate:9.1f} {slowest:10.3f}")
        return 0
    print(f"{'level':16} {args.against:>12} {'now':>9} {'ratio':>6}   "
          f"{'max step s: before':>18} {'now':>7}")
    for level, (rate, slowest) in after.items():
        old_rate, old_slowest = before[level]
        print(f"{level:16} {old_rate:12.1f} {rate:9.1f} {rate / old_rate:5.1f}x   "
              f"{old_slowest:18.3f} {slowest:7.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
