"""What a MiniGrid explorer that knows the physics and the view, but not the layout, scores: a
yardstick for exploring, between the agent (which learns both) and the optimal reward (which
knows the layout, benchmarks/minigrid_optimal.py).

    python benchmarks/minigrid_explorer.py                          # FourRooms, MultiRoom
    python benchmarks/minigrid_explorer.py --envs FourRooms --episodes 100 --actions moves

Every timestep it plans, over what it has seen, the cheapest way in timesteps (a turn, a step
forward, opening a closed door: one each) either to the goal, once seen, or else to the
nearest pose from which MiniGrid's 7 x 7 view would show a cell not seen yet (walls and
closed doors seen so far hide what is behind them, as MiniGrid's own view does; a cell not
seen hides nothing). Of poses equally near, the one that shows the most (``--rules
nearest``); or, of the poses at most 6 timesteps further than the nearest, the one that shows
the most per timestep of the way (``--rules rate``). Then it takes the first action of that
way and plans again. With turns it never steps into lava or onto what it has not seen.

``--actions turns`` gives it MiniGrid's own turns and forward; ``--actions moves`` the four
moves the agent has (``nace_cli/adapters/minigrid.py``: turn to face a way, open a closed door
there, step forward), so that it can look aside only by walking, or by bumping into what is
there, as the agent can (a move toward a cell not seen steps into it where it is free, as
the agent's does). Greedy, so not optimal either: it is what a sound, simple explorer gets,
not the best any could.

Each episode is a layout of its own (``reset(seed=SEED + k)``, k = 0 .. EPISODES - 1); the
figure is the mean of MiniGrid's episode reward, ``1 - 0.9 * steps / max_steps``.
Needs the minigrid extra: pip install ".[minigrid]".
"""

from __future__ import annotations

import argparse
import heapq
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Optional

from minigrid_table import env_id_of, short_name

from nace_cli.adapters.minigrid import FORWARD, TOGGLE, TURN_LEFT, TURN_RIGHT

STEP = ((1, 0), (0, 1), (-1, 0), (0, -1))
"""``(dx, dy)`` of a step forward in MiniGrid's own coordinates, by direction number."""
VIEW = 7
WINDOW = 6
"""With the rule "rate": how many timesteps further than the nearest pose that shows
something a pose may lie and still be chosen for showing more per timestep."""


def _modules():
    import gymnasium
    import minigrid  # noqa: F401  (registers the environments)
    from minigrid.core.grid import Grid
    from minigrid.core.world_object import Floor
    return gymnasium, Grid, Floor


class Explorer:
    """One episode's knowledge of the layout and the plans made on it."""

    def __init__(self, core, moves: bool, rule: str = "nearest") -> None:
        _, Grid, Floor = _modules()
        self.core, self.moves, self.rule = core, moves, rule
        self.target: Optional[tuple[int, int, int]] = None
        self.target_cost = 0
        self.width, self.height = core.grid.width, core.grid.height
        self.known: dict[tuple[int, int], object] = {}
        """What is seen at each cell: the object (None for empty floor)."""
        self.marker = Floor("red")  # stands for a cell not seen: it hides nothing
        self.sketch = Grid(self.width, self.height)
        for x in range(self.width):
            for y in range(self.height):
                self.sketch.set(x, y, self.marker)

    def look(self) -> None:
        """Write what MiniGrid shows now into the known layout."""
        core = self.core
        _, mask = core.gen_obs_grid()
        for x in range(self.width):
            for y in range(self.height):
                where = core.relative_coords(x, y)
                if where is None or not mask[where[0], where[1]]:
                    continue
                thing = core.grid.get(x, y)
                self.known[(x, y)] = thing
                self.sketch.set(x, y, thing)  # walls and closed doors hide what is behind

    def shown(self, x: int, y: int, heading: int) -> int:
        """Cells not seen yet that the view from this pose would show."""
        if heading == 0:
            top_x, top_y = x, y - VIEW // 2
        elif heading == 1:
            top_x, top_y = x - VIEW // 2, y
        elif heading == 2:
            top_x, top_y = x - VIEW + 1, y - VIEW // 2
        else:
            top_x, top_y = x - VIEW // 2, y - VIEW + 1
        standing = self.sketch.get(x, y)
        self.sketch.set(x, y, None)  # a door it stands in is open
        view = self.sketch.slice(top_x, top_y, VIEW, VIEW)
        self.sketch.set(x, y, standing)
        for _ in range(heading + 1):
            view = view.rotate_left()
        mask = view.process_vis(agent_pos=(VIEW // 2, VIEW - 1))
        return sum(1 for i in range(VIEW) for j in range(VIEW)
                   if mask[i, j] and view.get(i, j) is self.marker)

    def _enterable(self, cell: tuple[int, int]) -> tuple[bool, int]:
        """Whether a step forward can go into ``cell`` as far as is known, and the timesteps
        spent opening it first."""
        if cell not in self.known:
            return False, 0
        thing = self.known[cell]
        if thing is None or thing.type in ("goal", "floor"):
            return True, 0
        if thing.type == "door" and not thing.is_locked:
            return True, 0 if thing.is_open else 1
        return False, 0

    def _edges(self, pose):
        """``(cost, next pose, first MiniGrid actions)`` of every action from ``pose``."""
        x, y, heading = pose
        if not self.moves:
            yield 1, (x, y, (heading - 1) % 4), (TURN_LEFT,)
            yield 1, (x, y, (heading + 1) % 4), (TURN_RIGHT,)
            dx, dy = STEP[heading]
            ok, opening = self._enterable((x + dx, y + dy))
            if ok:
                yield 1 + opening, (x + dx, y + dy, heading), (TOGGLE,) * opening + (FORWARD,)
            return
        for way in range(4):
            turn = (way - heading) % 4
            turns = (TURN_RIGHT,) * turn if turn < 3 else (TURN_LEFT,)
            dx, dy = STEP[way]
            ok, opening = self._enterable((x + dx, y + dy))
            if ok:
                yield len(turns) + opening + 1, (x + dx, y + dy, way), \
                    turns + (TOGGLE,) * opening + (FORWARD,)
            else:  # a bump: it looks that way and stays
                yield len(turns) + 1, (x, y, way), turns + (FORWARD,)

    def plan(self) -> tuple[int, ...]:
        """The MiniGrid actions of the first step of the cheapest way to the goal, or else to
        the pose to look from (:meth:`_search`); () when there is none."""
        goal = next((cell for cell, thing in self.known.items()
                     if thing is not None and thing.type == "goal"), None)
        return (goal is not None and self._search(goal)) or self._search(None)

    def _search(self, goal: Optional[tuple[int, int]]) -> tuple[int, ...]:
        """Dijkstra over poses by timesteps. To the goal where given; else to a pose that
        shows cells not seen: the nearest (``rule`` "nearest"; ties: the one that shows
        most), or the one that shows most per timestep of the way among those at most
        ``WINDOW`` timesteps further than the nearest (``rule`` "rate"). The pose chosen is
        kept while it still shows something and the way there is no longer than before."""
        core = self.core
        start = (int(core.agent_pos[0]), int(core.agent_pos[1]), int(core.agent_dir))
        frontier = [(0, 0, start, ())]
        done: dict[tuple, tuple[int, tuple]] = {}
        order = 0
        nearest = None
        best = None  # (value, pose, first actions)
        while frontier:
            cost, _, pose, first = heapq.heappop(frontier)
            if pose in done:
                continue
            done[pose] = (cost, first)
            if goal is not None:
                if (pose[0], pose[1]) == goal:
                    return first
            elif pose != start:
                if nearest is not None and cost > nearest + (WINDOW if self.rule == "rate"
                                                             else 0):
                    break
                shown = self.shown(*pose)
                if shown:
                    nearest = cost if nearest is None else nearest
                    value = shown / cost if self.rule == "rate" else shown
                    if best is None or value > best[0]:
                        best = (value, pose, first)
            for step_cost, after, actions in self._edges(pose):
                if after not in done:
                    order += 1
                    heapq.heappush(frontier, (cost + step_cost, order, after,
                                              first or actions))
        if goal is not None or best is None:
            return ()
        kept = self.target
        if kept is not None and kept in done and done[kept][0] <= self.target_cost - 1 and \
                self.shown(*kept):
            self.target_cost = done[kept][0]
            return done[kept][1]
        self.target, self.target_cost = best[1], done[best[1]][0]
        return best[2]


def one(job: tuple[str, int, str, str]) -> tuple[float, int, float]:
    """One episode: its reward, its timesteps and the seconds it took."""
    env_id, seed, actions, rule = job
    gymnasium, *_ = _modules()
    env = gymnasium.make(env_id, disable_env_checker=True)
    started = time.perf_counter()
    env.reset(seed=seed)
    core = env.unwrapped
    explorer = Explorer(core, actions == "moves", rule)
    explorer.look()
    reward, steps = 0.0, 0
    while True:
        plan = explorer.plan()
        if not plan:
            plan = (TURN_LEFT,)  # nothing left to see and no goal: wait the episode out
        for action in (plan if actions == "moves" else plan[:1]):
            _, reward, terminated, truncated, _ = env.step(action)
            steps += 1
            explorer.look()
            if terminated or truncated:
                env.close()
                return float(reward), steps, time.perf_counter() - started


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", nargs="+", default=["FourRooms", "MultiRoom-N2-S4"],
                        help="short names (FourRooms) or full MiniGrid ids")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0, help="layout of the first episode")
    parser.add_argument("--actions", nargs="+", choices=("turns", "moves"),
                        default=["turns", "moves"])
    parser.add_argument("--rules", nargs="+", choices=("nearest", "rate"),
                        default=["nearest", "rate"], help="how a pose to look from is chosen")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    try:
        _modules()
    except ImportError:
        sys.exit("minigrid_explorer.py needs the minigrid extra: pip install \".[minigrid]\"")
    env_ids = [env_id_of(name) for name in args.envs]
    kinds = [(mode, rule) for mode in args.actions for rule in args.rules]
    jobs = [(env_id, args.seed + k, mode, rule) for env_id in env_ids for mode, rule in kinds
            for k in range(args.episodes)]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        found = dict(zip(jobs, pool.map(one, jobs, chunksize=4)))
    print(f"greedy explorer, layout unknown: {args.episodes} episodes, layouts {args.seed} to "
          f"{args.seed + args.episodes - 1}")
    print(f"{'environment':24} {'actions':8} {'rule':8} {'mean':>6} {'min':>6} "
          f"{'timesteps':>9} {'failed':>6} {'s':>6}")
    for env_id in env_ids:
        for mode, rule in kinds:
            runs = [found[(env_id, args.seed + k, mode, rule)] for k in range(args.episodes)]
            rewards = [reward for reward, _, _ in runs]
            print(f"{short_name(env_id):24} {mode:8} {rule:8} {statistics.fmean(rewards):6.3f} "
                  f"{min(rewards):6.3f} {statistics.fmean(s for _, s, _ in runs):9.1f} "
                  f"{sum(reward == 0 for reward in rewards):6d} "
                  f"{sum(t for _, _, t in runs):6.1f}")


if __name__ == "__main__":
    main(sys.argv[1:])
