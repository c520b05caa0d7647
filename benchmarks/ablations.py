"""The paper's ablations (Appendix B): each inductive bias switched off on its own, beside the
default agent, on the MiniGrid table's environments and on food, soccer and keys-and-doors.

    python benchmarks/ablations.py                       # everything, 10 runs each
    python benchmarks/ablations.py --runs 3 --targets Empty-8x8 food
    python benchmarks/ablations.py --variants default no-attentional-bias \\
        --set curiosity_ceiling=1.0                      # any agent parameter, for every row

Each cell is ``nace eval``'s figure over ``--runs`` runs from no knowledge (MiniGrid: the mean
episode reward of the second half of 1,000 timesteps; a level: the reward gained in the second
half of 300), the rules learned (mean over runs) and the median agent steps per second. A second
table gives the default agent's rule counts on MiniGrid beside the paper's Appendix G: from 16
(walls and free space) to usually under 100.

Temporal locality has no switch; docs/agent.md says why. MiniGrid needs the minigrid extra.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

from levels import setting  # the --set parser of the level table
from minigrid_table import ENVIRONMENTS, env_id_of

from nace_cli.agent.config import AgentConfig
from nace_cli.study.evaluation import EvalSettings, evaluate_run, run_figure

LEVELS = ("food", "soccer", "keys-and-doors")
LEVEL_TIMESTEPS = 300
VARIANTS = {"default": {},
            "no-spatial-equivariance": {"spatial_equivariance": False},
            "no-attentional-bias": {"attentional_bias": False},
            "no-state-tracking": {"state_tracking": False}}
APPENDIX_G = (16, 100)
"""The paper's range of rules learned in its MiniGrid environments."""


def target_of(name: str) -> str:
    return name if name in LEVELS else f"minigrid:{env_id_of(name)}"


def one_run(job: tuple[str, str, int, AgentConfig, int]) -> tuple[str, str, float, int, float]:
    name, variant, run, config, timesteps = job
    settings = EvalSettings(target_of(name), timesteps, run, 1, config)
    outcome = evaluate_run(settings, run)
    rate = outcome.agent_steps / outcome.seconds if outcome.seconds > 0 else 0.0
    return name, variant, run_figure(outcome), outcome.rules, rate


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", nargs="+", default=list(ENVIRONMENTS) + list(LEVELS),
                        help="MiniGrid short names (as minigrid_table.py takes them) and levels")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--timesteps", type=int, default=1000, help="per MiniGrid run")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--set", dest="settings", nargs="*", default=[], metavar="NAME=VALUE",
                        help="agent settings for every variant, e.g. curiosity_ceiling=1.0")
    args = parser.parse_args(argv)
    base = replace(AgentConfig(), **dict(setting(text) for text in args.settings))
    jobs = [(name, variant, run, replace(base, **VARIANTS[variant]),
             LEVEL_TIMESTEPS if name in LEVELS else args.timesteps)
            for name in args.targets for variant in args.variants
            for run in range(1, args.runs + 1)]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        done = list(pool.map(one_run, jobs))
    cells = {}
    for name, variant, figure, rules, rate in done:
        cells.setdefault((name, variant), []).append((figure, rules, rate))

    print(f"{args.runs} runs each; figure (rules learned) steps/s"
          + (f"; with {' '.join(args.settings)}" if args.settings else ""))
    print(f"{'target':22}" + "".join(f"{v:>26}" for v in args.variants))
    for name in args.targets:
        row = []
        for variant in args.variants:
            runs = cells[(name, variant)]
            figure = statistics.fmean(f for f, _, _ in runs)
            rules = statistics.fmean(r for _, r, _ in runs)
            rate = statistics.median(s for _, _, s in runs)
            text = f"{figure:.3f}" if name not in LEVELS else f"{figure:.1f}"
            row.append(f"{text} ({rules:.0f}) {rate:.0f}")
        print(f"{name:22}" + "".join(f"{cell:>26}" for cell in row), flush=True)

    shown = [name for name in args.targets if name not in LEVELS]
    if shown and "default" in args.variants:
        low, high = APPENDIX_G
        print(f"\nrules learned by the default agent, beside the paper's Appendix G "
              f"({low} to usually under {high})")
        print(f"{'environment':22} {'mean':>6} {'fewest':>7} {'most':>6}  in the range")
        for name in shown:
            rules = [r for _, r, _ in cells[(name, "default")]]
            inside = sum(low <= r < high for r in rules)
            print(f"{name:22} {statistics.fmean(rules):6.0f} {min(rules):7d} {max(rules):6d}"
                  f"  {inside} of {len(rules)} runs")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
