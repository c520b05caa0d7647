"""The agent under action noise: each action replaced by a random one with probability
``--slippery``, on the shipped levels and on MiniGrid, for one or more truth-expectation
thresholds (the paper: a higher threshold helps under noise, but costs samples).

    python benchmarks/noise.py                                  # slippery 0 0.1 0.2 0.3
    python benchmarks/noise.py --thresholds 0.5 0.6 0.7 --slippery 0 0.1 0.2
    python benchmarks/noise.py --levels food soccer --envs     # levels only
    python benchmarks/noise.py --fixed --thresholds 0.5 0.6 0.7  # against fixed thresholds
    python benchmarks/noise.py --set slips_as_done=false         # any agent parameter
    python benchmarks/noise.py --reference --envs                # beside the reference

Levels: the mean score over seeds of ``--steps`` steps from no knowledge (the score and the
times the level's objective was brought about: the cup on the table earns no score), the
worst seed in brackets, and steps per second; each slippery column also gives the share of
the noise-free mean, and the last column the slowest step of any run of the row. MiniGrid (the minigrid
extra): ``nace eval``'s figure over ``--runs`` runs of ``--timesteps`` timesteps (the mean
episode reward of the second half), its worst run, and the wall time of the evaluation.

``--fixed`` adds, for every threshold, a row ``fixed``: the agent without what it does about
noise (``NOISE_MECHANISMS``: explaining slips, by prediction, by how the agent moved, by a
step that went nowhere, by a move off its line and by a stay that moved; learning a slip that
gains as the action it went as; rival evidence; doubt under noise and what a move that went
its own way vouches for; plans wary of slips; learning the agent's cell from its own line
only), so that a fixed threshold is all it has, as in the paper; the rows ``agent`` are the
agent as it is.

``--reference`` adds, for every level, a row ``ref``: the all-knowing reference (``nace
oracle``) under the same noise, with the same seeds. Its share of its own noise-free score is
what noise costs a player that knows the physics and sees everything: the part of the agent's
loss that no learning could avoid.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.runner import run
from nace_cli.study.reference import run_reference
from nace_cli.world.level import resolve_level
from nace_cli.world.simulator import GridWorld

from levels import setting  # the --set parser of the level table

LEVELS = ["food", "keys-and-doors", "pong", "egg-delivery", "soccer", "electric-fences",
          "sokoban-puzzle", "cup-on-table", "food-with-cat"]
ENVIRONMENTS = ["MiniGrid-Empty-16x16-v0", "MiniGrid-DoorKey-8x8-v0"]
NOISE_MECHANISMS = ("explain_slips", "slips_by_moves", "wayless_slips", "slips_as_done",
                    "still_slips", "off_line_slips", "rival_evidence", "doubt_under_noise",
                    "vouched_moves", "wary_of_slips", "own_line_only")
"""What the agent does about noise; ``--fixed`` turns it off."""


def config(variant: str, threshold: float, settings: dict) -> AgentConfig:
    off = {name: False for name in NOISE_MECHANISMS} if variant == "fixed" else {}
    return replace(AgentConfig(), **settings, threshold=threshold, **off)


def level_run(job: tuple[str, int, int, float, float, str, dict]) -> tuple[tuple, int, float]:
    level, seed, steps, slippery, threshold, variant, settings = job
    env = GridWorld(resolve_level(level), slippery=slippery or None)
    if variant == "ref":
        result = run_reference(env, steps, seed)
    else:
        agent = NaceAgent(env.spec, config(variant, threshold, settings), seed=seed)
        result = run(env, agent, steps, seed)
    return ((level, slippery, threshold, variant), result.score + result.objectives,
            result.steps / result.seconds, result.slowest_step)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slippery", nargs="+", type=float, default=[0.0, 0.1, 0.2, 0.3])
    parser.add_argument("--thresholds", nargs="+", type=float, default=[0.5])
    parser.add_argument("--levels", nargs="*", default=LEVELS)
    parser.add_argument("--envs", nargs="*", default=ENVIRONMENTS,
                        help="MiniGrid environment ids; none: levels only")
    parser.add_argument("--seeds", nargs="+", type=int, default=list(range(1, 11)))
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--timesteps", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--fixed", action="store_true",
                        help="also each threshold without the agent's noise mechanisms")
    parser.add_argument("--reference", action="store_true",
                        help="also the all-knowing reference under the same noise (levels)")
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE",
                        help="agent settings other than the defaults, for every row but ref")
    args = parser.parse_args(argv)
    settings = dict(setting(text) for text in args.set)
    if "threshold" in settings:
        parser.error("the threshold is set by --thresholds, not --set")
    noises = args.slippery
    rows = [(t, v) for t in args.thresholds for v in (("fixed", "agent") if args.fixed
                                                       else ("agent",))]
    columns = "".join(f"{'slippery ' + format(p, 'g'):>26}" for p in noises)
    if args.levels:
        level_rows = rows + ([(None, "ref")] if args.reference else [])
        jobs = [(level, seed, args.steps, p, t, v, settings) for level in args.levels
                for t, v in level_rows for p in noises for seed in args.seeds]
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            done = list(pool.map(level_run, jobs))
        print(f"levels: {args.steps} steps, seeds {' '.join(map(str, args.seeds))}; mean score "
              f"(worst seed) share of the noise-free mean, steps/s; the slowest step of the row"
              + (f"; with {' '.join(args.set)}" if args.set else ""))
        print(f"{'level':16} {'threshold':>9} {'':6}{columns} {'slowest s':>10}")
        for level in args.levels:
            for t, v in level_rows:
                cells, clean, slowest = [], None, 0.0
                for p in noises:
                    runs = [(score, rate) for key, score, rate, _ in done
                            if key == (level, p, t, v)]
                    slowest = max([slowest] + [step for key, _, _, step in done
                                               if key == (level, p, t, v)])
                    mean = statistics.mean(score for score, _ in runs)
                    clean = mean if p == 0 else clean
                    share = f"{mean / clean:4.0%}" if clean and p else "    "
                    rate = statistics.median(rate for _, rate in runs)
                    worst = min(score for score, _ in runs)
                    cells.append(f"{mean:8.1f} ({worst:3d}) {share} {rate:6.0f}")
                threshold = "" if t is None else f"{t:9.2f}"
                print(f"{level:16} {threshold:>9} {v:6}"
                      + "".join(f"{cell:>26}" for cell in cells) + f" {slowest:10.3f}",
                      flush=True)
    if args.envs:
        from nace_cli.study.evaluation import EvalSettings, run_evaluation

        print(f"\nMiniGrid: {args.runs} runs x {args.timesteps} timesteps; mean (worst run), "
              f"wall s")
        print(f"{'environment':26} {'threshold':>9} {'':6}{columns}")
        for env_id in args.envs:
            for t, v in rows:
                cells = []
                for p in noises:
                    evaluation = EvalSettings(f"minigrid:{env_id}", args.timesteps, args.runs,
                                              1, config(v, t, settings), p or None)
                    s = run_evaluation(evaluation, jobs=args.jobs).summary
                    cells.append(f"{s.mean:6.3f} ({min(s.per_run):5.3f}) {s.seconds:7.1f}")
                print(f"{env_id:26} {t:9.2f} {v:6}" + "".join(f"{cell:>26}" for cell in cells),
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
