"""Run the paper's MiniGrid table (8 environments, 10 runs of 1,000 timesteps each, from no
knowledge) and print it beside the paper's NACE and the original system's numbers.

    python benchmarks/minigrid_table.py                 # the whole table, default horizon
    python benchmarks/minigrid_table.py --horizon 8     # the paper's short-horizon study
    python benchmarks/minigrid_table.py --envs DoorKey-6x6 BabyAI-GoToLocal-v0 --runs 3

Needs the minigrid extra: pip install ".[minigrid]".
"""

from __future__ import annotations

import argparse
import re
import sys
import time

from nace_cli.agent.config import AgentConfig
from nace_cli.errors import NaceError
from nace_cli.study.evaluation import EvalSettings, run_evaluation

ENVIRONMENTS = ("DistShift2", "LavaGapS7", "SimpleCrossingS11N5", "Unlock", "Empty-8x8",
                "DoorKey-8x8", "DoorKey-6x6", "Empty-16x16")
TARGETS = {"DistShift2": 0.93, "LavaGapS7": 0.85, "SimpleCrossingS11N5": 0.90, "Unlock": 0.92,
           "Empty-8x8": 0.93, "DoorKey-8x8": 0.93, "DoorKey-6x6": 0.93, "Empty-16x16": 0.93}
"""What this implementation set out to reach (issue 5)."""
ORIGINAL = {"DistShift2": 0.87, "LavaGapS7": 0.74, "SimpleCrossingS11N5": 0.88, "Unlock": 0.89,
            "Empty-8x8": 0.84, "DoorKey-8x8": 0.91, "Empty-16x16": 0.91}
"""The original system, measured with 1 or 2 runs each (second half of 1,000 timesteps)."""
PAPER = {AgentConfig.horizon: {"DistShift2": 0.93, "DoorKey-8x8": 0.92, "Empty-16x16": 0.91,
               "DoorKey-6x6": 0.93},
         8: {"DoorKey-8x8": 0.48, "Empty-16x16": 0.41, "DoorKey-6x6": 0.93}}
"""The paper's NACE: DistShift2 from section 4, the rest from its planning-horizon table."""


FAMILIES = ("MiniGrid-", "BabyAI-")
VERSION = re.compile(r"-v\d+$")


def env_id_of(name: str) -> str:
    """A full id from a short name: ``DoorKey-8x8`` is ``MiniGrid-DoorKey-8x8-v0``; ids of a
    family (``BabyAI-GoToLocal-v0``) and versioned names are kept as they are."""
    if not name.startswith(FAMILIES):
        name = f"MiniGrid-{name}"
    return name if VERSION.search(name) else f"{name}-v0"


def short_name(env_id: str) -> str:
    """``MiniGrid-DoorKey-8x8-v0`` is ``DoorKey-8x8``; other families keep their prefix."""
    name = VERSION.sub("", env_id)
    return name[len("MiniGrid-"):] if name.startswith("MiniGrid-") else name


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", nargs="+", default=list(ENVIRONMENTS),
                        help="short names (DoorKey-8x8) or full MiniGrid ids")
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--timesteps", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--horizon", type=int, default=AgentConfig.horizon)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--paper", action="store_true",
                        help="also evaluate the paper's agent (every addition with a switch "
                             "off) and print its mean beside each")
    args = parser.parse_args(argv)
    env_ids = [env_id_of(name) for name in args.envs]
    try:
        from nace_cli.adapters.minigrid import environment_ids
        known = set(environment_ids())
    except NaceError as error:
        parser.error(str(error))
    unknown = [env_id for env_id in env_ids if env_id not in known]
    if unknown:
        parser.error(f"no MiniGrid environment {', '.join(unknown)}")
    default = args.horizon == AgentConfig.horizon
    config = AgentConfig(horizon=args.horizon)
    print(f"{args.runs} runs x {args.timesteps} timesteps, seeds {args.seed}.."
          f"{args.seed + args.runs - 1}, horizon {args.horizon}, {args.jobs} jobs; "
          f"reward: mean episode reward over the second half of the budget")
    header = (f"{'environment':22} {'mean':>6} {'std':>6} {'min':>6} {'target':>7} "
              f"{'paper':>6} {'original':>8} {'1st success':>11} {'episodes':>8} {'wall s':>7}"
              + (f" {'--paper':>7} {'min':>6} {'wall s':>7}" if args.paper else ""))
    print(header)
    started = time.perf_counter()
    for env_id in env_ids:
        short = short_name(env_id)
        settings = EvalSettings(f"minigrid:{env_id}", args.timesteps, args.runs, args.seed,
                                config)
        s = run_evaluation(settings, jobs=args.jobs).summary

        def figure(table: dict) -> str:
            return f"{table[short]:.2f}" if short in table else "-"
        first = f"{s.first_success:.0f}" if s.first_success is not None else "-"
        beside = ""
        if args.paper:
            p = run_evaluation(EvalSettings(f"minigrid:{env_id}", args.timesteps, args.runs,
                                            args.seed, config.as_paper()),
                               jobs=args.jobs).summary
            beside = f" {p.mean:7.3f} {min(p.per_run):6.3f} {p.seconds:7.1f}"
        print(f"{short:22} {s.mean:6.3f} {s.std:6.3f} {min(s.per_run):6.3f} "
              f"{figure(TARGETS) if default else '-':>7} "
              f"{figure(PAPER.get(args.horizon, {})):>6} "
              f"{figure(ORIGINAL) if default else '-':>8} {first:>11} "
              f"{s.episodes:8.1f} {s.seconds:7.1f}{beside}", flush=True)
    print(f"total wall time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
