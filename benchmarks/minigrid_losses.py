"""Where a MiniGrid environment's late losses come from. Each run is stepped as `nace eval`
steps it, and every step of the second half that cost a point is sorted by how it came about.

    python benchmarks/minigrid_losses.py                          # Dynamic-Obstacles-6x6, seeds 1-10
    python benchmarks/minigrid_losses.py --envs LavaCrossingS9N1 --seeds 1 2 3
    python benchmarks/minigrid_losses.py --set stays_unless_placed=false

A losing step is sorted by four things:
- the agent's behaviour (ACHIEVE, CURIOUS, EXPLORE, BABBLE);
- what its rules foresaw of the step: `loss`, `harmless`, or `boxed in` (every action foreseen
  to lose);
- what stood in the cell the action went toward, read from the environment. The agent never
  reads it; this script does, to say what the agent could not see.
- whether the agent faced that way when it chose the action. A move straight ahead steps at
  once. A move that turns first gives whatever moves by itself a timestep to move, and the
  adapter ends the move with the turns where the cell ahead changed meanwhile.

Each run's figure is `nace eval`'s: the mean reward of the episodes that ended in the second
half of the budget. It is printed beside the run so that it can be checked against
`nace eval minigrid:ENV --runs N --seed 1`: both step the same runs. Needs the minigrid extra:
pip install ".[minigrid]".
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

from levels import setting  # the --set parser of the level table
from minigrid_table import env_id_of, short_name


def one_run(job: tuple[str, int, int, dict]) -> tuple[str, int, float, int, Counter]:
    """One run: its figure, its episodes of the second half, and its late losses by kind."""
    from nace_cli.adapters.minigrid import HEADING, STEP
    from nace_cli.agent.config import AgentConfig
    from nace_cli.agent.rules import direction_word
    from nace_cli.runner import AgentRun
    from nace_cli.study.evaluation import Recording, RunOutcome, run_figure
    from nace_cli.targets import new_agent, open_target

    env_id, seed, budget, settings = job
    target = open_target("minigrid:" + env_id)
    env, core = target.env, target.env.core
    agent = new_agent(target, AgentConfig(**settings), seed)
    stepper = AgentRun(env, agent, seed)
    outcome = RunOutcome(1, seed, budget, episodic=target.episodic)
    recording = Recording(outcome)
    losses: Counter = Counter()
    while recording.done < budget:
        decision = stepper.next_decision()
        predictor, start = agent.model()  # what the decision was made on; looking changes nothing
        boxed = all(
            foreseen is not None and foreseen.avoided
            for foreseen in (predictor.predict(start.cells, start.anchors, start.inventory,
                                               action, keep=False)
                             for action in env.spec.actions))
        word = direction_word(decision.action)
        walked_into, facing = "-", "-"
        if word is not None:
            heading = HEADING[word]
            drow, dcol = STEP[heading]
            x, y = (int(v) for v in core.agent_pos)
            cell = core.grid.get(x + dcol, y + drow)
            walked_into = "floor" if cell is None else cell.type
            facing = "ahead" if int(core.agent_dir) == heading else "turn"
        step = stepper.step().outcome
        if recording.done + step.timesteps > budget:  # as `nace eval`: an overrun counts for
            break                                     # nothing and ends the run
        gained = step.payoff if step.payoff is not None else step.reward
        recording.add(step.timesteps, gained, step.episode_end)
        if gained < 0 and recording.done > budget / 2:
            expected = decision.expected
            foreseen = "boxed in" if boxed else (
                "loss" if expected is not None and expected.avoided else "harmless")
            losses[decision.behaviour, foreseen, walked_into, facing] += 1
    recording.close()
    late = sum(1 for episode in outcome.episodes if episode.timestep > budget / 2)
    return env_id, seed, run_figure(outcome), late, losses


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", nargs="+", default=["Dynamic-Obstacles-6x6"])
    parser.add_argument("--seeds", nargs="+", type=int, default=list(range(1, 11)))
    parser.add_argument("--timesteps", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE",
                        help="agent settings other than the defaults")
    args = parser.parse_args(argv)
    settings = dict(setting(text) for text in args.set)
    jobs = [(env_id_of(name), seed, args.timesteps, settings) for name in args.envs
            for seed in args.seeds]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        runs = list(pool.map(one_run, jobs))
    print(f"{args.timesteps} timesteps a run; losses are those of the second half"
          + (f"; {' '.join(args.set)}" if args.set else ""))
    for env_id in dict.fromkeys(job[0] for job in jobs):
        mine = [run for run in runs if run[0] == env_id]
        figures = [run[2] for run in mine]
        total: Counter = Counter()
        print(f"\n{short_name(env_id)}: mean {sum(figures) / len(figures):.3f}, "
              f"worst {min(figures):.3f}")
        print(f"{'seed':>5} {'figure':>7} {'episodes':>8} {'losses':>6}")
        for _, seed, figure, late, losses in mine:
            print(f"{seed:5d} {figure:7.3f} {late:8d} {sum(losses.values()):6d}")
            total.update(losses)
        print(f"\n{'losses':>6}  {'behaviour':9} {'foreseen':9} {'walked into':12} facing")
        for (behaviour, foreseen, walked_into, facing), count in total.most_common():
            print(f"{count:6d}  {behaviour:9} {foreseen:9} {walked_into:12} {facing}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
