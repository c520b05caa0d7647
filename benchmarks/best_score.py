"""The best score a level allows within a number of steps, found by trying every way through
the simulator, and the best it still allows once the first loss is taken at a given cell.

    python benchmarks/best_score.py                          # sokoban-puzzle, 300 steps
    python benchmarks/best_score.py --level keys-and-doors --steps 150

Breadth-first over every state the level can reach (its cells, the agent, the inventory and
the score), so it is for small levels where nothing happens at random (no object reappears on
a random cell, no slippery floor); it stops with a message where something would. It tells
which results a level allows at all: for the sokoban puzzle, whether an agent that steps onto
some fence before it knows what fences do can still reach a given score.
"""

from __future__ import annotations

import argparse
import copy
import sys
from typing import Optional

from nace_cli.world import GridWorld, resolve_level

Cell = tuple[int, int]


class ChanceDrawn(Exception):
    """The level drew a random number: its outcomes are not one tree of states."""


class NoChance:
    """Stands in for the simulator's random generator, so that no draw goes unnoticed."""

    def random(self, *args, **kwargs):
        raise ChanceDrawn

    integers = random


def key_of(env: GridWorld) -> tuple:
    board = env.board
    return (tuple(map(tuple, board.cells)), tuple(sorted(board.held.items())), env.score)


def clone(env: GridWorld) -> GridWorld:
    twin = copy.copy(env)
    twin.board = copy.copy(env.board)
    twin.board.cells = [list(row) for row in env.board.cells]
    twin.board.held = dict(env.board.held)
    return twin


def best_scores(env: GridWorld, steps: int) -> tuple[int, dict[Optional[Cell], int]]:
    """The best score within ``steps``, and per cell where a first loss can be taken (None:
    taking none), the best score of the ways whose first loss is taken there."""
    env.reset(seed=0)
    env.rng = env.board.rng = NoChance()
    frontier = [(env, None)]
    seen = {(key_of(env), None)}
    best: dict[Optional[Cell], int] = {None: 0}
    for _ in range(steps):
        following = []
        for state, first_loss in frontier:
            for action in env.spec.actions:
                nxt = clone(state)
                observation = nxt.step(action)
                loss_at = first_loss
                if first_loss is None and observation.reward < 0:
                    loss_at = nxt.board.agent
                key = (key_of(nxt), loss_at)
                if key in seen:
                    continue
                seen.add(key)
                best[loss_at] = max(best.get(loss_at, nxt.score), nxt.score)
                if not nxt.done:
                    following.append((nxt, loss_at))
        frontier = following
        if not frontier:
            break
    return max(best.values()), best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--level", default="sokoban-puzzle")
    parser.add_argument("--steps", type=int, default=300)
    args = parser.parse_args()
    try:
        best, by_first_loss = best_scores(GridWorld(resolve_level(args.level)), args.steps)
    except ChanceDrawn:
        sys.exit(f"{args.level}: something in this level happens at random; this search is "
                 "for levels where nothing does")
    print(f"{args.level}, {args.steps} steps: best score {best}")
    print(f"  taking no loss: {by_first_loss[None]}")
    for cell in sorted(c for c in by_first_loss if c is not None):
        print(f"  first loss at row {cell[0]}, column {cell[1]}: {by_first_loss[cell]}")


if __name__ == "__main__":
    main()
