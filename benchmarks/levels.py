"""Run the NACE agent headless on shipped levels over several seeds and print how well and how
fast it learned: score (at checkpoints), steps to the first reward, rules, wall time, speed.

    python benchmarks/levels.py                      # the original levels, seeds 1-5, 300 steps
    python benchmarks/levels.py --levels food pong --steps 600 --seeds 1 2 3 --jobs 2
    python benchmarks/levels.py --paper              # and the paper's agent beside it
"""

from __future__ import annotations

import argparse
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import fields

from nace_cli.agent.agent import NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.runner import run
from nace_cli.world import GridWorld, resolve_level

ORIGINAL = ["food", "keys-and-doors", "pong", "egg-delivery", "soccer", "electric-fences",
            "sokoban-puzzle", "cup-on-table", "food-with-cat"]
CHECKPOINTS = (50, 100, 200, 300, 600)
OBJECTIVE_EVENTS = {"cup-on-table": ("cup on table",), "pong": ("catch",)}
"""Events worth counting where the score alone does not tell the story."""


def one_run(job: tuple[str, int, int, dict]) -> dict:
    level_name, seed, steps, settings = job
    env = GridWorld(resolve_level(level_name))
    agent = NaceAgent(env.spec, AgentConfig(**settings), seed=seed)
    result = run(env, agent, steps, seed)
    half = steps // 2
    first_half = result.score_at.get(half, 0)
    return {
        "level": level_name, "seed": seed, "score": result.score,
        "checkpoints": {k: result.score_at[k] for k in CHECKPOINTS if k in result.score_at},
        "first_reward": result.first_reward_step, "rules": len(agent.knowledge.rules),
        "seconds": result.seconds, "slowest": result.slowest_step,
        "events": dict(result.events), "first_events": dict(result.first_event_step),
        "behaviours": dict(result.behaviours),
        "halves": (first_half, result.score - first_half),
    }


def setting(text: str) -> tuple[str, object]:
    """``NAME=VALUE`` as an AgentConfig field and a value of that field's type."""
    name, _, value = text.partition("=")
    default = getattr(AgentConfig(), name, None)
    if name not in {field.name for field in fields(AgentConfig)}:
        raise SystemExit(f"levels.py: no agent setting named {name!r}")
    if isinstance(default, bool) or default is None:
        return name, value.lower() in ("1", "true", "yes", "on")
    return name, type(default)(value)


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", default=ORIGINAL)
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--verbose", action="store_true", help="one line per run as well")
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE",
                        help="agent settings other than the defaults, e.g. horizon=50 "
                             "world_curiosity=true")
    parser.add_argument("--paper", action="store_true",
                        help="also run the paper's agent (every addition with a switch off) "
                             "and print its figures beside these")
    args = parser.parse_args(argv)
    settings = dict(setting(text) for text in args.set)
    paper = {field.name: getattr(AgentConfig(**settings).as_paper(), field.name)
             for field in fields(AgentConfig)}
    jobs = [(level, seed, args.steps, settings) for level in args.levels for seed in args.seeds]
    if args.paper:
        jobs += [(level, seed, args.steps, paper) for level in args.levels
                 for seed in args.seeds]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        everything = list(pool.map(one_run, jobs))
    results = everything[:len(everything) // 2] if args.paper else everything
    marks = [k for k in CHECKPOINTS if k <= args.steps]
    header = (f"{'level':16} {'mean score':>10} {'per seed':>22} "
              + " ".join(f"{'@' + str(k):>6}" for k in marks)
              + f" {'1st rwd':>8} {'rules':>6} {'wall s':>7} {'steps/s':>8} {'max step s':>10}")
    print(f"{args.steps} steps, seeds {' '.join(map(str, args.seeds))}"
          + (f", {' '.join(args.set)}" if args.set else ""))
    print(header)
    for level in args.levels:
        rows = [r for r in results if r["level"] == level]
        scores = [r["score"] for r in rows]
        firsts = [r["first_reward"] for r in rows if r["first_reward"] is not None]
        seconds = statistics.mean(r["seconds"] for r in rows)
        at = " ".join(f"{statistics.mean(r['checkpoints'].get(k, 0) for r in rows):6.1f}"
                      for k in marks)
        first = f"{statistics.mean(firsts):8.1f}" if firsts else f"{'-':>8}"
        print(f"{level:16} {statistics.mean(scores):10.1f} {' '.join(map(str, scores)):>22} {at}"
              f" {first} {statistics.mean(r['rules'] for r in rows):6.0f} {seconds:7.2f}"
              f" {args.steps / seconds:8.0f} {max(r['slowest'] for r in rows):10.3f}")
        for event in OBJECTIVE_EVENTS.get(level, ()):
            counts = [r["events"].get(event, 0) for r in rows]
            firsts = [r["first_events"][event] for r in rows if event in r["first_events"]]
            print(f"    '{event}': {statistics.mean(counts):.1f} per run ({' '.join(map(str, counts))})"
                  + (f", first at step {statistics.mean(firsts):.0f} on average" if firsts else ""))
        if args.verbose:
            for r in rows:
                print(f"    seed {r['seed']}: score {r['score']} halves {r['halves']} "
                      f"events {r['events']} behaviours {r['behaviours']}")


    if args.paper:
        beside(args.levels, results, everything[len(results):], args.steps)


def beside(levels: list[str], ours: list[dict], paper: list[dict], steps: int) -> None:
    """Mean score, worst seed and speed of this agent and of the paper's, level by level."""
    print("\nbeside the paper's agent (--paper: every addition with a switch turned off)")
    print(f"{'level':16} {'mean':>7} {'paper':>7} {'worst':>6} {'paper':>6} "
          f"{'steps/s':>8} {'paper':>8}")
    for level in levels:
        figures = []
        for results in (ours, paper):
            rows = [r for r in results if r["level"] == level]
            figures.append((statistics.mean(r["score"] for r in rows),
                            min(r["score"] for r in rows),
                            steps * len(rows) / sum(r["seconds"] for r in rows)))
        (mean, worst, rate), (paper_mean, paper_worst, paper_rate) = figures
        print(f"{level:16} {mean:7.1f} {paper_mean:7.1f} {worst:6d} {paper_worst:6d} "
              f"{rate:8.0f} {paper_rate:8.0f}")


if __name__ == "__main__":
    main(sys.argv[1:])
