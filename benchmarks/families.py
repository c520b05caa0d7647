"""The agent on families of generated maps, against the all-knowing reference on the same maps
and seeds: how much of what can be had it gets, on maps nobody tuned it on.

    python benchmarks/families.py                        # every kind, both sizes, maps 1-10
    python benchmarks/families.py --kinds soccer food --maps 3 --steps 300 --jobs 2
    python benchmarks/families.py --set paid_shortcuts=false
    python benchmarks/families.py --full-view            # the agent sees the whole map

For every kind, maps generated with map seeds 1 to ``--maps`` at each size (the shipped
12 x 7 and 24 x 12), each run with agent seeds ``--seeds``; the reference runs the same map
with the same world seed. A run's score is its score plus the times it brought about the
level's objective (the cup on the table, which earns no score). Per kind and size it prints:
the agent's mean score and the reference's; the ratio (the mean over runs of agent over
reference, runs where the reference scores 0 left out) and the worst run's; the share of runs
under 20% of the reference's score, counting only runs where the reference scores 3 or more;
and the agent's median steps per second.

``--full-view`` gives the agent the reference's view of the whole map, so that how much of a
gap is the agent's partial view, and how much its learning, can be read off.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))

from levels import setting  # noqa: E402  (the --set parser of the level table)

from nace_cli.agent.agent import NaceAgent  # noqa: E402
from nace_cli.atomic import write_atomic  # noqa: E402
from nace_cli.agent.config import AgentConfig  # noqa: E402
from nace_cli.runner import run  # noqa: E402
from nace_cli.study.reference import run_reference  # noqa: E402
from nace_cli.world.generate import KINDS, generate  # noqa: E402
from nace_cli.world.level import parse_level  # noqa: E402
from nace_cli.world.simulator import GridWorld  # noqa: E402
from nace_cli.study import reference  # noqa: E402
from nace_cli.world import generate as generate_module, objects, search, simulator  # noqa: E402

SIZES = ((12, 7), (24, 12))
LOW_SHARE = 0.2
"""A run under this share of the reference's score counts as a collapse."""
LOW_COUNTS_FROM = 3
"""Collapses are counted only where the reference scores at least this much."""


def one_run(job: tuple) -> dict:
    who, kind, size, map_seed, seed, steps, settings, full_view = job
    text = generate(kind, size[0], size[1], map_seed)
    level = parse_level(text, source=f"{kind}-{size[0]}x{size[1]}-{map_seed}")
    if full_view and who == "nace":
        level = dataclasses.replace(level, view=(level.width, level.height))
    world = GridWorld(level)
    if who == "reference":
        result = run_reference(world, steps, seed)
    else:
        agent = NaceAgent(world.spec, AgentConfig(**settings), seed=seed)
        result = run(world, agent, steps, seed)
    return {"who": who, "kind": kind, "size": size, "map": map_seed, "seed": seed,
            "score": result.score + result.objectives, "steps_per_second":
            result.steps_per_second, "slowest": result.slowest_step}


def _cell_key(kind: str, size: tuple[int, int], map_seed: int, seed: int) -> str:
    return f"{kind} {size[0]}x{size[1]} map {map_seed} seed {seed}"


def _reference_version() -> str:
    """A digest of the code the reference's runs depend on: the generators, the objects, the
    simulator, the search and the reference itself."""
    digest = hashlib.sha256()
    for module in (generate_module, objects, simulator, search, reference):
        digest.update(Path(module.__file__).read_bytes())
    return digest.hexdigest()[:16]


def _kept_reference(path: Optional[Path], steps: int) -> dict:
    """The reference's runs kept in ``path`` for this many steps by the same code (none if it
    holds others)."""
    if path is None or not path.exists():
        return {}
    kept = json.loads(path.read_text(encoding="utf-8"))
    same = kept.get("steps") == steps and kept.get("version") == _reference_version()
    return kept["runs"] if same else {}


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kinds", nargs="+", default=list(KINDS), choices=list(KINDS))
    parser.add_argument("--sizes", nargs="+", default=[f"{w}x{h}" for w, h in SIZES],
                        help="WIDTHxHEIGHT, e.g. 12x7 24x12")
    parser.add_argument("--maps", type=int, default=10, help="map seeds 1 to MAPS")
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--full-view", action="store_true",
                        help="the agent sees the whole map, as the reference does")
    parser.add_argument("--verbose", action="store_true", help="one line per map as well")
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE",
                        help="agent settings other than the defaults")
    parser.add_argument("--reference", type=Path, metavar="FILE.json",
                        help="keep the reference's runs here: read them if the file holds "
                             "them (for these steps, made by the same code), else run them "
                             "and write it (they do not depend on --set)")
    args = parser.parse_args(argv)
    sizes = [tuple(int(n) for n in text.split("x")) for text in args.sizes]
    settings = dict(setting(text) for text in args.set)
    cells = [(kind, size, map_seed, seed) for kind in args.kinds for size in sizes
             for map_seed in range(1, args.maps + 1) for seed in args.seeds]
    kept = _kept_reference(args.reference, args.steps)
    jobs = [(who, kind, size, map_seed, seed, args.steps, settings, args.full_view)
            for kind, size, map_seed, seed in cells for who in ("nace", "reference")
            if who == "nace" or _cell_key(kind, size, map_seed, seed) not in kept]
    started = time.perf_counter()
    results = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for done, row in enumerate(pool.map(one_run, jobs, chunksize=1), start=1):
            results.append(row)
            print(f"\r{done}/{len(jobs)} runs, {time.perf_counter() - started:.0f} s",
                  end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    for row in results:
        if row["who"] == "reference":
            kept[_cell_key(row["kind"], tuple(row["size"]), row["map"], row["seed"])] = row
    if args.reference is not None:
        text = json.dumps({"steps": args.steps, "version": _reference_version(),
                           "runs": kept}, sort_keys=True)
        write_atomic(args.reference, lambda stream: stream.write(text))
    runs = {(r["who"], r["kind"], tuple(r["size"]), r["map"], r["seed"]): r
            for r in results if r["who"] == "nace"}
    runs.update({("reference", *cell): kept[_cell_key(*cell)] for cell in cells})
    print(f"{args.steps} steps, maps 1-{args.maps}, agent seeds "
          f"{' '.join(map(str, args.seeds))}" + (f", {' '.join(args.set)}" if args.set else "")
          + (", the agent with a full view" if args.full_view else ""))
    print(f"{'kind':16} {'size':>6} {'nace':>7} {'ref':>7} {'ratio':>6} {'worst':>6} "
          f"{'<20%':>6} {'steps/s':>8} {'max step s':>10}")
    for kind in args.kinds:
        for size in sizes:
            pairs = [(runs[("nace", kind, size, m, s)], runs[("reference", kind, size, m, s)])
                     for m in range(1, args.maps + 1) for s in args.seeds]
            ratios = [n["score"] / r["score"] for n, r in pairs if r["score"] > 0]
            counted = [(n, r) for n, r in pairs if r["score"] >= LOW_COUNTS_FROM]
            low = sum(n["score"] < LOW_SHARE * r["score"] for n, r in counted)
            ratio = f"{statistics.mean(ratios):6.2f}" if ratios else f"{'-':>6}"
            worst = f"{min(ratios):6.2f}" if ratios else f"{'-':>6}"
            share = f"{low}/{len(counted)}" if counted else "-"
            print(f"{kind:16} {size[0]:>3}x{size[1]:<2} "
                  f"{statistics.mean(n['score'] for n, _ in pairs):7.1f} "
                  f"{statistics.mean(r['score'] for _, r in pairs):7.1f} {ratio} {worst} "
                  f"{share:>6} {statistics.median(n['steps_per_second'] for n, _ in pairs):8.0f}"
                  f" {max(n['slowest'] for n, _ in pairs):10.3f}")
            if args.verbose:
                for n, r in pairs:
                    print(f"    map {n['map']} seed {n['seed']}: nace {n['score']} "
                          f"reference {r['score']}")
    print(f"wall time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
