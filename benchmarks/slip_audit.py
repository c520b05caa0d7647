"""What the agent made of its slips: the simulator's own record of each step's action beside
the agent's verdict, on the shipped levels under action noise.

    python benchmarks/slip_audit.py                        # slippery 0.1, seeds 1 to 10
    python benchmarks/slip_audit.py --slippery 0.3 --levels soccer pong
    python benchmarks/slip_audit.py --set off_line_slips=false

A slip here is a step on which the world carried out another action than the one asked for
(a random action that happens to be the one asked is no slip). For every level it prints,
summed over the seeds: the steps, the slips, how many of them the agent took for slips
(``seen``), how many of those it named the action that was carried out (``named``), and the
false alarms: steps that went as asked which the agent took for slips. A slip not seen is
learned from as a step of the action asked for; a false alarm throws a step away. The
simulator's record (``GridWorld.carried_out``) is read by this harness only, never by the
agent.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.runner import AgentRun
from nace_cli.world.level import resolve_level
from nace_cli.world.simulator import GridWorld

from levels import setting  # the --set parser of the level table
from noise import LEVELS

COLUMNS = ("steps", "slips", "seen", "named", "false alarms")


def audit(job: tuple[str, int, int, float, dict]) -> tuple[str, dict[str, int]]:
    level, seed, steps, slippery, settings = job
    env = GridWorld(resolve_level(level), slippery=slippery)
    agent = NaceAgent(env.spec, replace(AgentConfig(), **settings), seed=seed)
    stepper = AgentRun(env, agent, seed)
    counts = dict.fromkeys(COLUMNS, 0)
    for _ in range(steps):
        report = stepper.step()
        asked, done = report.decision.action, env.carried_out
        counts["steps"] += 1
        if done != asked:
            counts["slips"] += 1
            counts["seen"] += agent.slipped is not None
            counts["named"] += agent.slipped == done
        elif agent.slipped is not None:
            counts["false alarms"] += 1
    return level, counts


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slippery", type=float, default=0.1)
    parser.add_argument("--levels", nargs="+", default=LEVELS)
    parser.add_argument("--seeds", nargs="+", type=int, default=list(range(1, 11)))
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--set", nargs="*", default=[], type=setting, metavar="NAME=VALUE",
                        help="agent settings other than the defaults")
    args = parser.parse_args(argv)
    settings = dict(args.set)
    jobs = [(level, seed, args.steps, args.slippery, settings)
            for level in args.levels for seed in args.seeds]
    totals = {level: dict.fromkeys(COLUMNS, 0) for level in args.levels}
    with ProcessPoolExecutor(args.jobs) as pool:
        for level, counts in pool.map(audit, jobs):
            for column, count in counts.items():
                totals[level][column] += count
    seeds = " ".join(map(str, args.seeds))
    print(f"slippery {args.slippery}, {args.steps} steps, seeds {seeds}; summed over seeds")
    print(f"{'level':<16}" + "".join(f"{column:>14}" for column in COLUMNS) + f"{'seen %':>9}")
    for level, counts in totals.items():
        share = f"{100 * counts['seen'] / counts['slips']:.0f}" if counts["slips"] else "-"
        print(f"{level:<16}" + "".join(f"{counts[column]:>14}" for column in COLUMNS)
              + f"{share:>9}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
