"""Run the paper's MiniGrid table (8 environments, 10 runs of 1,000 timesteps each, from no
knowledge) and print it beside the paper's NACE and the original system's numbers.

    python benchmarks/minigrid_table.py                 # the whole table, default horizon
    python benchmarks/minigrid_table.py --horizon 8     # the paper's short-horizon study
    python benchmarks/minigrid_table.py --envs DoorKey-6x6 BabyAI-GoToLocal-v0 --runs 3
    python benchmarks/minigrid_table.py --table unseen  # environments the paper did not use,
                                                        # with the best possible reward beside
    python benchmarks/minigrid_table.py --actions explicit --envs KeyCorridorS3R1

Every run of every row goes to one pool of ``--jobs`` workers, so a row has no wall time of
its own: ``runs s`` is the seconds of its runs added up, ``run s`` its slowest run, and the
last line the whole table's wall time.

Needs the minigrid extra: pip install ".[minigrid]".
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Optional

from nace_cli.agent.config import AgentConfig
from nace_cli.errors import NaceError
from nace_cli.study.evaluation import (EvalSettings, RunOutcome, check_target, evaluate_task,
                                       summarise)
from nace_cli.study.pool import Task, run_tasks

ENVIRONMENTS = ("DistShift2", "LavaGapS7", "SimpleCrossingS11N5", "Unlock", "Empty-8x8",
                "DoorKey-8x8", "DoorKey-6x6", "Empty-16x16")
UNSEEN = ("KeyCorridorS3R1", "FourRooms", "MultiRoom-N2-S4", "Dynamic-Obstacles-6x6",
          "UnlockPickup", "LavaCrossingS9N1", "RedBlueDoors-6x6")
"""Environments the paper did not use, chosen to cover keys, doors, boxes, balls, lava and
moving obstacles (docs/minigrid.md)."""
TABLES = {"paper": ENVIRONMENTS, "unseen": UNSEEN}
TARGETS = {"DistShift2": 0.93, "LavaGapS7": 0.85, "SimpleCrossingS11N5": 0.90, "Unlock": 0.92,
           "Empty-8x8": 0.93, "DoorKey-8x8": 0.93, "DoorKey-6x6": 0.93, "Empty-16x16": 0.93,
           "KeyCorridorS3R1": 0.85, "FourRooms": 0.80, "MultiRoom-N2-S4": 0.78,
           "Dynamic-Obstacles-6x6": 0.60}
"""What this implementation set out to reach (issues 5 and 13)."""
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


def optimal_rewards(env_ids: list[str], seeds: list[int], jobs: int) -> dict[str, float]:
    """The mean best possible episode reward of each environment over ``seeds``."""
    from nace_cli.study.minigrid_reference import best_episode_reward

    searches = [(env_id, seed) for env_id in env_ids for seed in seeds]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        found = list(pool.map(best_episode_reward, *zip(*searches)))
    return {env_id: statistics.fmean(found[i * len(seeds):(i + 1) * len(seeds)])
            for i, env_id in enumerate(env_ids)}


def action_mode(env_id: str, actions: Optional[str]) -> str:
    from nace_cli.adapters.minigrid import MiniGridWorld
    return MiniGridWorld(env_id, actions=actions).mode_name()


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", choices=list(TABLES), default="paper",
                        help="paper: the paper's eight; unseen: environments it did not use, "
                             "with the best possible reward beside each")
    parser.add_argument("--envs", nargs="+",
                        help="short names (DoorKey-8x8) or full MiniGrid ids (instead of a "
                             "table)")
    parser.add_argument("--actions", default=None, help="the action mode (default: auto)")
    parser.add_argument("--optimal", action=argparse.BooleanOptionalAction, default=None,
                        help="print the best possible reward beside each (mean over "
                             "--optimal-seeds; default: for the unseen table)")
    parser.add_argument("--optimal-seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--timesteps", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--horizon", type=int, default=AgentConfig.horizon)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--paper", action="store_true",
                        help="also evaluate the paper's agent (every addition with a switch "
                             "off) and print its mean beside each")
    args = parser.parse_args(argv)
    env_ids = [env_id_of(name) for name in (args.envs or TABLES[args.table])]
    optimal = args.table == "unseen" if args.optimal is None else args.optimal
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
    best = optimal_rewards(env_ids, args.optimal_seeds, args.jobs) if optimal else {}
    if optimal:
        print(f"optimal: mean best possible episode reward over seeds "
              f"{' '.join(map(str, args.optimal_seeds))} (benchmarks/minigrid_optimal.py)")
    header = (f"{'environment':22} {'mean':>6} {'std':>6} {'min':>6} {'target':>7} "
              + (f"{'optimal':>7} " if optimal else "")
              + f"{'paper':>6} {'original':>8} {'1st success':>11} {'episodes':>8} "
              f"{'runs s':>7} {'run s':>6} {'actions':>10}"
              + (f" {'--paper':>7} {'min':>6} {'runs s':>7}" if args.paper else ""))
    print(header)
    started = time.perf_counter()
    variants = {"nace": config, **({"paper": config.as_paper()} if args.paper else {})}
    plan = {(env_id, name): EvalSettings(f"minigrid:{env_id}", args.timesteps, args.runs,
                                         args.seed, agent, actions=args.actions)
            for env_id in env_ids for name, agent in variants.items()}
    outcomes: dict[tuple[str, str], dict[int, RunOutcome]] = {key: {} for key in plan}
    shown = 0

    def finished(key: tuple, outcome: RunOutcome, error) -> None:
        nonlocal shown
        outcomes[key[:2]][key[2]] = outcome
        while shown < len(env_ids) and all(  # each row once it and those above it are done
                len(outcomes[(env_ids[shown], name)]) == args.runs for name in variants):
            print_row(env_ids[shown])
            shown += 1

    def summary(env_id: str, name: str):
        runs = [outcomes[(env_id, name)][run] for run in range(1, args.runs + 1)]
        return summarise(plan[(env_id, name)], runs, sum(o.seconds for o in runs)), runs

    def print_row(env_id: str) -> None:
        short = short_name(env_id)
        s, runs = summary(env_id, "nace")
        slowest = max(outcome.seconds for outcome in runs)

        def figure(table: dict) -> str:
            return f"{table[short]:.2f}" if short in table else "-"
        first = f"{s.first_success:.0f}" if s.first_success is not None else "-"
        beside = ""
        if args.paper:
            p, _ = summary(env_id, "paper")
            beside = f" {p.mean:7.3f} {min(p.per_run):6.3f} {p.seconds:7.1f}"
        ceiling = f"{best[env_id]:7.3f} " if optimal else ""
        print(f"{short:22} {s.mean:6.3f} {s.std:6.3f} {min(s.per_run):6.3f} "
              f"{figure(TARGETS) if default else '-':>7} {ceiling}"
              f"{figure(PAPER.get(args.horizon, {})):>6} "
              f"{figure(ORIGINAL) if default else '-':>8} {first:>11} "
              f"{s.episodes:8.1f} {s.seconds:7.1f} {slowest:6.1f} "
              f"{action_mode(env_id, args.actions):>10}{beside}", flush=True)
    for settings in plan.values():
        check_target(settings)  # a bad one fails here, before any run
    # every run of every row in one pool: no row waits for the last run of the one above
    run_tasks([Task((*key, run), evaluate_task, (settings, run))
               for key, settings in plan.items() for run in range(1, args.runs + 1)],
              args.jobs, finished)
    print(f"total wall time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
