"""Print the best possible episode reward of MiniGrid environments, by breadth-first search over
copies of the environment with its layout known (nace_cli/study/minigrid_reference.py): the
ceiling that the agent's figures in docs/minigrid.md are read against.

    python benchmarks/minigrid_optimal.py                       # the unseen table, seeds 0-4
    python benchmarks/minigrid_optimal.py --envs DoorKey-8x8 --seeds 0 1 2

Needs the minigrid extra: pip install ".[minigrid]".
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from minigrid_table import TABLES, env_id_of, short_name

from nace_cli.study.minigrid_reference import MAX_STATES, best_episode_reward


def one(job: tuple[str, int, int]) -> tuple[float, float]:
    env_id, seed, max_states = job
    started = time.perf_counter()
    return best_episode_reward(env_id, seed, max_states), time.perf_counter() - started


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", nargs="+", default=list(TABLES["unseen"]),
                        help="short names (DoorKey-8x8) or full MiniGrid ids")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    parser.add_argument("--max-states", type=int, default=MAX_STATES)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    env_ids = [env_id_of(name) for name in args.envs]
    jobs = [(env_id, seed, args.max_states) for env_id in env_ids for seed in args.seeds]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        found = dict(zip(jobs, pool.map(one, jobs)))
    print(f"best episode reward by search with the layout known, seeds "
          f"{' '.join(map(str, args.seeds))}")
    print(f"{'environment':28} {'mean':>6} {'min':>6}  per seed{'':26} search s")
    for env_id in env_ids:
        rewards = [found[(env_id, seed, args.max_states)][0] for seed in args.seeds]
        seconds = sum(found[(env_id, seed, args.max_states)][1] for seed in args.seeds)
        per_seed = " ".join(f"{reward:.3f}" for reward in rewards)
        print(f"{short_name(env_id):28} {statistics.fmean(rewards):6.3f} {min(rewards):6.3f}  "
              f"{per_seed:34} {seconds:8.1f}")


if __name__ == "__main__":
    main(sys.argv[1:])
