"""How fast the agent runs: steps per second and the slowest step on every shipped level, for
the code here and, with --against, for a git revision, side by side in one run.

    python benchmarks/speed.py                        # this tree, seeds 1-5, 300 steps
    python benchmarks/speed.py --against HEAD~3       # and that revision, in a worktree
    python benchmarks/speed.py --levels food soccer --seeds 1 2 3
    python benchmarks/speed.py --against pure         # this install, and as pure Python
    python benchmarks/speed.py --against HEAD~3 --paired   # each run by both codes at once

The code measured is the installed package's (or PYTHONPATH's), compiled where the install
compiled it (the header says how many of its modules are); a revision is built in its
worktree the same way (compiled where this code is and it can be, else pure Python, with a
line saying so).

Figures are the median over seeds of each run's steps per second (two runs at a time by
default, as on the 2-core machine the targets are set for), and the slowest single step over
all seeds. With ``--repeats N`` every run is made N times, the two codes in turn, and each
run's fastest repeat (and the least of its slowest steps) is kept: a machine shared with
other work can slow either code by a third from one minute to the next. With ``--paired``
each run is made by both codes at the same time, one on each core, run after run, so that
whatever slows the machine slows both alike; the ratio per run is printed too (its median
over seeds, and the least and the greatest). The agent's time is measured by the run itself
(`RunResult.seconds`): deciding, learning and the world's step, not starting Python.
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
from contextlib import contextmanager
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path
from typing import Iterator, Optional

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


def measure(levels: list[str], seeds: list[int], steps: int, jobs: int) -> list[list]:
    """One run of every level and seed: ``[level, seed, steps per second, slowest step]``."""
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return [list(run) for run in
                pool.map(one_run, [(lv, s, steps) for lv in levels for s in seeds])]


def summary(runs: list[list], levels: list[str]) -> dict:
    """``{level: [steps per second, slowest step]}``: of each level and seed, the fastest of
    its repeats and the least of their slowest steps (the runs least disturbed by whatever
    else the machine did); then the median over seeds, and the slowest over seeds."""
    best: dict[tuple, list] = {}
    for level, seed, rate, slowest in runs:
        kept = best.setdefault((level, seed), [rate, slowest])
        kept[0], kept[1] = max(kept[0], rate), min(kept[1], slowest)
    return {level: [statistics.median(v[0] for k, v in best.items() if k[0] == level),
                    max(v[1] for k, v in best.items() if k[0] == level)] for level in levels}


def serve() -> None:
    """Runs asked for on stdin, one ``level seed steps`` a line, each answered on stdout as
    one JSON line ``[level, seed, steps per second, slowest step]``, until stdin ends."""
    for line in sys.stdin:
        level, seed, steps = line.split()
        print(json.dumps(list(one_run((level, int(seed), int(steps))))), flush=True)


class Server:
    """A child process of this script that makes the runs it is asked for, one at a time."""

    def __init__(self, env: dict, cwd: Optional[str] = None) -> None:
        self.process = subprocess.Popen([sys.executable, str(Path(__file__).resolve()),
                                         "--serve"], env=env, cwd=cwd, text=True,
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def ask(self, level: str, seed: int, steps: int) -> None:
        self.process.stdin.write(f"{level} {seed} {steps}\n")
        self.process.stdin.flush()

    def answer(self) -> list:
        line = self.process.stdout.readline()
        if not line:
            raise SystemExit("a measuring process ended without answering")
        return json.loads(line)

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait()


def paired(servers: tuple[Server, Server], levels: list[str], seeds: list[int],
           steps: int) -> tuple[list[list], list[list]]:
    """Every run made by both servers at once: their runs, in the same order."""
    first, second = [], []
    for level in levels:
        for seed in seeds:
            for server in servers:
                server.ask(level, seed, steps)
            first.append(servers[0].answer())
            second.append(servers[1].answer())
    return first, second


def child(argv: list[str], env: dict, cwd: Optional[str] = None) -> list[list]:
    """One measurement by a child process running this script."""
    return json.loads(subprocess.run([sys.executable, str(Path(__file__).resolve()), "--json",
                                      *argv], env=env, check=True, capture_output=True,
                                     text=True, cwd=cwd).stdout)


@contextmanager
def other_code(against: Optional[str]) -> Iterator[Optional[tuple[dict, Optional[str]]]]:
    """The environment and folder to run the code compared with in: ``against`` checked out
    in a temporary worktree and imported from there, or, for ``pure``, this code as pure
    Python."""
    if against is None:
        yield None
    elif against == "pure":
        import nace_cli

        yield dict(os.environ, **{nace_cli.PURE_PYTHON: "1"}), None
    else:
        with tempfile.TemporaryDirectory(prefix="nace-speed-") as folder:
            tree = Path(folder) / "tree"
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet",
                            str(tree), against], check=True)
            try:
                _compile_like_this(tree)
                yield dict(os.environ, PYTHONPATH=str(tree)), folder
            finally:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(tree)], check=False)


def _compile_like_this(tree: Path) -> None:
    """Build the revision in ``tree`` in place the way this code is built: compiled where
    this install's agent modules are and the revision has a ``setup.py`` that compiles, so
    that the two are measured alike; otherwise it runs as pure Python, and a line says so."""
    import nace_cli

    if not nace_cli.compiled_modules():
        return
    if (tree / "setup.py").exists():
        built = subprocess.run([sys.executable, "setup.py", "-q", "build_ext", "--inplace"],
                               cwd=tree, capture_output=True, text=True)
        if built.returncode == 0 and any(path.name.endswith(tuple(EXTENSION_SUFFIXES))
                                         for path in (tree / "nace_cli" / "agent").iterdir()):
            return
    print("the revision is measured as pure Python: it does not compile here",
          file=sys.stderr)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", default=LEVELS)
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=1,
                        help="measure each this many times, the two codes in turn, and keep "
                        "each run's fastest")
    parser.add_argument("--against", metavar="REVISION",
                        help="also measure this git revision (e.g. HEAD~3, main), or 'pure': "
                        "this code as pure Python")
    parser.add_argument("--paired", action="store_true",
                        help="with --against: make each run by both codes at the same time, "
                        "one on each core")
    parser.add_argument("--json", action="store_true", help="print the runs as JSON")
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.serve:
        serve()
        return 0
    if args.paired and args.against is None:
        parser.error("--paired needs --against")
    shared = ["--levels", *args.levels, "--seeds", *map(str, args.seeds),
              "--steps", str(args.steps), "--jobs", str(args.jobs)]
    if args.json:
        print(json.dumps(measure(args.levels, args.seeds, args.steps, args.jobs)))
        return 0
    import nace_cli

    before_runs, after_runs = [], []
    with other_code(args.against) as other:
        if args.paired:
            servers = (Server(other[0], other[1]), Server(dict(os.environ)))
            try:
                for _ in range(args.repeats):
                    old, new = paired(servers, args.levels, args.seeds, args.steps)
                    before_runs += old
                    after_runs += new
            finally:
                for server in servers:
                    server.close()
        else:
            for _ in range(args.repeats):
                if other is not None:
                    before_runs += child(shared, *other)
                after_runs += measure(args.levels, args.seeds, args.steps, args.jobs)
    after = summary(after_runs, args.levels)
    at_once = "each run by both codes at once" if args.paired else f"{args.jobs} at a time"
    print(f"{args.steps} steps, seeds {' '.join(map(str, args.seeds))}, {at_once},"
          f" best of {args.repeats}; median steps/s over seeds, slowest step over all (code in "
          f"{Path(nace_cli.__file__).parent.parent}, {len(nace_cli.compiled_modules())} of "
          f"its {len(nace_cli.COMPILED)} agent modules compiled)")
    if other is None:
        print(f"{'level':16} {'steps/s':>9} {'max step s':>10}")
        for level, (rate, slowest) in after.items():
            print(f"{level:16} {rate:9.1f} {slowest:10.3f}")
        return 0
    before = summary(before_runs, args.levels)
    print(f"{'level':16} {args.against:>12} {'now':>9} {'ratio':>6}   "
          f"{'max step s: before':>18} {'now':>7}" + ("   run by run: median (least-most)"
                                                      if args.paired else ""))
    for level, (rate, slowest) in after.items():
        old_rate, old_slowest = before[level]
        line = (f"{level:16} {old_rate:12.1f} {rate:9.1f} {rate / old_rate:5.1f}x   "
                f"{old_slowest:18.3f} {slowest:7.3f}")
        if args.paired:
            ratios = [new[2] / old[2] for old, new in zip(before_runs, after_runs)
                      if new[0] == level]
            line += (f"   {statistics.median(ratios):.2f}x ({min(ratios):.2f}-"
                     f"{max(ratios):.2f})")
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
