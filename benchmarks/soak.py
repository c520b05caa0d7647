"""Run the agent for many steps on each level and print, every 1,000 steps, the rule count, the
knowledge remembered in all (rules plus forgotten ones), the process's peak memory and the speed:
a check that nothing grows without bound.

    python benchmarks/soak.py                         # every shipped level, 5,000 steps
    python benchmarks/soak.py --levels pong soccer --steps 2000 --jobs 2
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.runner import run
from nace_cli.world import GridWorld, resolve_level, shipped_level_names

EVERY = 1000


def soak(job: tuple[str, int, int]) -> str:
    level_name, seed, steps = job
    env = GridWorld(resolve_level(level_name))
    agent = NaceAgent(env.spec, AgentConfig(), seed=seed)
    marks: list[str] = []
    started = time.perf_counter()

    def note(report) -> None:
        if report.step % EVERY == 0:
            peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            marks.append(f"{report.step:>6}: score {report.score:>4} rules "
                         f"{len(agent.knowledge.rules):>4} remembered "
                         f"{len(agent.knowledge.rules) + len(agent.knowledge.forgotten):>5} "
                         f"peak {peak_mib:6.0f} MiB {report.step / (time.perf_counter() - started):6.0f}"
                         " steps/s")

    result = run(env, agent, steps, seed, note)
    return (f"{level_name} (seed {seed}, slowest step {result.slowest_step:.3f} s)\n  "
            + "\n  ".join(marks))


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", default=shipped_level_names())
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for report in pool.map(soak, [(level, args.seed, args.steps) for level in args.levels]):
            print(report, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
