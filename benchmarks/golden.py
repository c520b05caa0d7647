"""Check the agent against its golden trajectories, or renew them, and say how long each took.

    python benchmarks/golden.py            # compare every case with tests/golden/trajectories.json
    python benchmarks/golden.py --renew    # record them again (a commit that changes behaviour)
    python benchmarks/golden.py --targets food pong --jobs 2

The same comparison is a test (tests/test_golden.py); this script is for renewing the file and
for seeing at a glance which cases changed and how fast each ran.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from nace_cli.study import golden

FILE = Path(__file__).resolve().parent.parent / "tests" / "golden" / "trajectories.json"


def timed(case: golden.Case) -> tuple[golden.Case, golden.Trajectory, float]:
    tick = time.perf_counter()
    found = golden.trajectory(case)
    return case, found, time.perf_counter() - tick


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--renew", action="store_true", help="write the file anew")
    parser.add_argument("--targets", nargs="+", help="only these targets")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    chosen = [case for case in golden.cases()
              if not args.targets or case.target in args.targets]
    kept = golden.load(FILE) if FILE.exists() else {}
    changed = 0
    found_all = dict(kept)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for case, found, seconds in pool.map(timed, chosen):
            found_all[case.name] = found
            old = kept.get(case.name)
            verdict = "new" if old is None else (old.difference(found) or "same")
            changed += verdict != "same"
            print(f"{case.name:44} {len(found.actions):4d} steps"
                  f" score {found.score:4d} {seconds:7.2f} s  {verdict}", flush=True)
    if args.renew:
        golden.save(FILE, found_all)
        print(f"wrote {FILE}")
    return 1 if changed and not args.renew else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
