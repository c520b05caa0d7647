"""What one prediction costs: run the agent to a step, record every prediction asked for by
the first decision from there that makes at least 500 (a search of some size), and replay
them against the same predictor, cold (its caches empty) and warm. Where the planner's time
goes, per call.

    python benchmarks/predict_cost.py                          # food-with-cat, step 60, seed 1
    python benchmarks/predict_cost.py --level soccer --step 100

It also prints how many focus cells (anchors) a prediction looks at, and how many of those
have rules for the action: the work of one call grows with both.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

from nace_cli.agent.config import AgentConfig
from nace_cli.agent.predictor import Predictor
from nace_cli.runner import AgentRun
from nace_cli.targets import new_agent, open_target


MIN_CALLS = 500
"""A decision with fewer predictions than this (a kept plan, a near gain) is passed over."""


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--level", default="food-with-cat")
    parser.add_argument("--step", type=int, default=60, help="steps to take before measuring")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    target = open_target(args.level)
    agent = new_agent(target, AgentConfig(), args.seed)
    stepper = AgentRun(target.env, agent, args.seed)
    for _ in range(args.step):
        stepper.step()
    calls: list[tuple] = []
    made = Predictor.predict_anew

    def recording(self, *call):
        calls.append(call)
        return made(self, *call)
    for _ in range(500):  # the first decision from here that makes a search of some size
        calls.clear()
        Predictor.predict_anew = recording
        try:
            stepper.next_decision()  # the run's own decision: the step then takes it
        finally:
            Predictor.predict_anew = made
        if len(calls) >= MIN_CALLS:
            break
        stepper.step()
    predictor, _ = agent.model()
    if not calls:
        print(f"{args.level}: no decision asked for a prediction", file=sys.stderr)
        return 1
    anchors = statistics.mean(len(call[1]) for call in calls)
    ruled = statistics.mean(
        sum(1 for q in call[1] if call[0][q] in predictor.groups.get((call[3], call[2]), {}))
        for call in calls)
    print(f"{args.level}, seed {args.seed}, decision at step {stepper.result.steps + 1}: "
          f"{len(calls)} predictions, {anchors:.1f} anchors each, {ruled:.1f} with rules")
    for _ in range(args.repeats):
        predictor.cache.clear()
        tick = time.perf_counter()
        for call in calls:
            predictor.predict_anew(*call)
        cold = time.perf_counter() - tick
        tick = time.perf_counter()
        for call in calls:
            predictor.predict_anew(*call)
        warm = time.perf_counter() - tick
        print(f"cold {1e6 * cold / len(calls):6.2f} us per prediction   "
              f"warm {1e6 * warm / len(calls):6.2f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
