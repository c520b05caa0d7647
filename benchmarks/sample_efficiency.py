"""The paper's headline, side by side: the timesteps NACE needs against deep-RL baselines to
reach 90% of the best reward there is, on MiniGrid tasks and shipped levels.

    python benchmarks/sample_efficiency.py                      # everything (hours)
    python benchmarks/sample_efficiency.py --targets minigrid:MiniGrid-Empty-8x8-v0 \\
        --algorithms ppo --budgets 100000 --runs 1

Needs the baselines extra: pip install ".[baselines]".

For each target, NACE runs ``--nace-timesteps`` timesteps (``nace eval``'s runs) and each
baseline trains for each budget, every run from nothing. A learner *reaches* 90% at the first
bucket of its learning curve (``nace plot``'s curve, the mean over runs per bucket of
``--bucket`` timesteps) from which the mean stays at 90% of the best reward or more for
``--hold`` buckets. The best reward is:

- MiniGrid: the best episode reward, found by breadth-first search over copies of the
  environment with its layout known, averaged over the runs' seeds;
- a level without episode ends: what the all-knowing reference (``nace oracle``) gains per
  bucket, over the whole run.

It prints the timesteps to reach it (or "not within budget") and the ratio to NACE's.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Optional

from nace_cli.agent.config import AgentConfig
from nace_cli.study.baselines import BaselineSettings, train
from nace_cli.study.evaluation import EvalSettings, evaluate, learning_curve, write_csv
from nace_cli.targets import MINIGRID_PREFIX, is_minigrid

TARGETS = ["minigrid:MiniGrid-Empty-8x8-v0", "minigrid:MiniGrid-DoorKey-6x6-v0",
           "minigrid:MiniGrid-Unlock-v0", "food", "soccer"]
SHARE = 0.9


def best_reward(target: str, seeds: list[int], timesteps: int, bucket: int) -> float:
    if is_minigrid(target):
        env_id = target[len(MINIGRID_PREFIX):]
        from nace_cli.study.minigrid_reference import best_episode_reward
        return statistics.fmean(best_episode_reward(env_id, seed) for seed in seeds)
    from nace_cli.study.reference import run_reference
    from nace_cli.world.level import resolve_level
    from nace_cli.world.simulator import GridWorld

    gains = [run_reference(GridWorld(resolve_level(target)), timesteps, seed).score
             for seed in seeds]
    return statistics.fmean(gains) * bucket / timesteps


def reached(outcomes, bucket: int, goal: float, hold: int):
    """The end of the first bucket from which the curve stays at ``goal`` or above for
    ``hold`` buckets (or to its end): a lucky episode is not learning."""
    episodes = [e for outcome in outcomes for e in outcome.episodes]
    points = learning_curve(episodes, bucket)
    for index, point in enumerate(points):
        if all(later.mean >= goal for later in points[index:index + hold]):
            return point.timestep
    return None


def keep(folder: Optional[Path], target: str, learner: str, budget: int, outcomes) -> None:
    if folder is not None:
        name = target.replace(MINIGRID_PREFIX, "").replace("MiniGrid-", "").replace("-v0", "")
        write_csv(outcomes, folder / f"{name}-{learner}-{budget}.csv")


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", nargs="+", default=TARGETS)
    parser.add_argument("--algorithms", nargs="+", default=["ppo", "a2c", "dqn"])
    parser.add_argument("--budgets", nargs="+", type=int, default=[10_000, 100_000],
                        help="timesteps per baseline run (add 1000000 to go further)")
    parser.add_argument("--nace-timesteps", type=int, default=1000)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--bucket", type=int, default=100)
    parser.add_argument("--hold", type=int, default=5,
                        help="buckets in a row the curve must stay at 90%% to count")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--csv", type=Path, metavar="FOLDER",
                        help="also write each learner's rows there, as nace eval --out does "
                             "(TARGET-LEARNER-BUDGET.csv), for nace plot")
    args = parser.parse_args(argv)
    seeds = list(range(args.seed, args.seed + args.runs))
    print(f"{args.runs} runs each (seeds {seeds[0]}..{seeds[-1]}); reaching = the mean over runs "
          f"of a bucket of {args.bucket} timesteps at {SHARE:.0%} of the best reward or more, "
          f"for {args.hold} buckets in a row")
    print(f"{'target':34} {'learner':8} {'budget':>8} {'best':>7} {'reached at':>12} "
          f"{'x NACE':>8} {'wall s':>7}")
    for target in args.targets:
        best = best_reward(target, seeds, args.nace_timesteps, args.bucket)
        goal = SHARE * best
        started = time.perf_counter()
        nace = evaluate(EvalSettings(target, args.nace_timesteps, args.runs, args.seed,
                                     AgentConfig()), jobs=args.jobs)
        first = reached(nace, args.bucket, goal, args.hold)
        keep(args.csv, target, "nace", args.nace_timesteps, nace)
        print(f"{target:34} {'nace':8} {args.nace_timesteps:>8} {best:>7.3f} "
              f"{first if first else 'not within budget':>12} {'':>8} "
              f"{time.perf_counter() - started:>7.1f}", flush=True)
        for algorithm in args.algorithms:
            for budget in args.budgets:
                started = time.perf_counter()
                runs = train(BaselineSettings(algorithm, target, budget, args.runs, args.seed),
                             jobs=args.jobs)
                when = reached(runs, args.bucket, goal, args.hold)
                keep(args.csv, target, algorithm, budget, runs)
                ratio = f"{when / first:.0f}x" if when and first else "-"
                print(f"{target:34} {algorithm:8} {budget:>8} {best:>7.3f} "
                      f"{when if when else 'not within budget':>12} {ratio:>8} "
                      f"{time.perf_counter() - started:>7.1f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
