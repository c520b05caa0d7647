"""How much the live view slows the agent down: the same seeded runs headless and drawn live
(at --delay 0, into a terminal-sized console that writes to nowhere), wall time and steps per
second side by side.

    python benchmarks/live_view.py                       # food, seeds 1-3, 300 steps
    python benchmarks/live_view.py --levels food orchard --steps 200 --width 120 --height 40
"""

from __future__ import annotations

import argparse
import io
import time

from rich.console import Console

from nace_cli.agent.config import AgentConfig
from nace_cli.ui.live import Watch
from nace_cli.runner import AgentRun, prepare, run
from nace_cli.world import resolve_level


def headless(level: str, seed: int, steps: int) -> tuple[float, int]:
    env, agent = prepare(resolve_level(level), AgentConfig(), seed)
    started = time.perf_counter()
    result = run(env, agent, steps, seed)
    return time.perf_counter() - started, result.score


def live(level: str, seed: int, steps: int, width: int, height: int) -> tuple[float, int, int]:
    env, agent = prepare(resolve_level(level), AgentConfig(), seed)
    sink = io.StringIO()
    console = Console(file=sink, width=width, height=height, force_terminal=True,
                      color_system="truecolor")
    started = time.perf_counter()
    stepper = AgentRun(env, agent, seed)
    watch = Watch(stepper, console, delay=0.0, steps=steps)
    watch.loop()
    seconds = time.perf_counter() - started
    return seconds, stepper.finish().score, sink.getvalue().count("\x1b[H")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", default=["food"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--width", type=int, default=120)
    parser.add_argument("--height", type=int, default=40)
    args = parser.parse_args()
    print(f"{'level':<16}{'seed':>5}{'headless s':>12}{'live s':>9}{'headless/s':>12}"
          f"{'live/s':>9}{'ratio':>7}{'frames':>8}  same score")
    for level in args.levels:
        for seed in args.seeds:
            quiet, quiet_score = headless(level, seed, args.steps)
            drawn, drawn_score, frames = live(level, seed, args.steps, args.width, args.height)
            print(f"{level:<16}{seed:>5}{quiet:>12.2f}{drawn:>9.2f}"
                  f"{args.steps / quiet:>12.1f}{args.steps / drawn:>9.1f}"
                  f"{quiet / drawn:>7.2f}{frames:>8}  {quiet_score == drawn_score}")


if __name__ == "__main__":
    main()
