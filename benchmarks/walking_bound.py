"""What an all-knowing walker could score on a level where eaten food reappears on a random
free cell: the mean length of the shortest way between two free cells, and so about how many
foods fit into a number of steps, first keeping off cells that cost points (fences), then with
the best few of those cells cleared (each costs its points once).

    python benchmarks/walking_bound.py                       # electric-fences, 300 steps
    python benchmarks/walking_bound.py --level food --steps 300 --clear 0

It knows the map and where every food will be, which the agent does not: an upper bound for
an agent that walks round such cells, and a figure of what clearing them is worth.
"""

from __future__ import annotations

import argparse
import itertools
from collections import deque

from nace_cli.world import resolve_level
from nace_cli.world.objects import TYPES_BY_NAME

Cell = tuple[int, int]


def walkable(level, cleared: frozenset[Cell]) -> set[Cell]:
    """Cells a walker that keeps off losses may stand on: free floor, food, the agent's start,
    and the costly cells it cleared."""
    cells = set()
    for r, row in enumerate(level.rows):
        for c, glyph in enumerate(row):
            kind = TYPES_BY_NAME[level.type_of(glyph)]
            if (r, c) in cleared or kind.agent or (kind.enterable and kind.score >= 0):
                cells.add((r, c))
    return cells


def mean_way(cells: set[Cell], ends: set[Cell]) -> float:
    """Mean shortest way between two distinct cells of ``ends``, walking on ``cells``."""
    total = pairs = 0
    for start in ends:
        distance = {start: 0}
        queue = deque([start])
        while queue:
            r, c = queue.popleft()
            for step in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
                if step in cells and step not in distance:
                    distance[step] = distance[(r, c)] + 1
                    queue.append(step)
        for end in ends:
            if end != start and end in distance:
                total += distance[end]
                pairs += 1
    return total / pairs if pairs else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--level", default="electric-fences")
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--clear", type=int, default=4, help="most costly cells to clear")
    args = parser.parse_args()
    level = resolve_level(args.level)
    costly = [(r, c) for r, row in enumerate(level.rows) for c, glyph in enumerate(row)
              if TYPES_BY_NAME[level.type_of(glyph)].score < 0]
    print(f"{level.name}: {len(costly)} cells that cost points, {args.steps} steps")
    print(f"{'cleared':>7} {'mean way':>9} {'foods':>6} {'net':>6}  cells")
    for count in range(min(args.clear, len(costly)) + 1):
        best = None
        for chosen in itertools.combinations(costly, count):
            cells = walkable(level, frozenset(chosen))
            way = mean_way(cells, cells)
            if best is None or way < best[0]:
                best = (way, chosen)
        way, chosen = best
        foods = args.steps / way
        points = sum(-TYPES_BY_NAME[level.type_of(level.rows[r][c])].score for r, c in chosen)
        print(f"{count:>7} {way:>9.2f} {foods:>6.1f} {foods - points:>6.1f}  "
              + " ".join(f"({r},{c})" for r, c in chosen))


if __name__ == "__main__":
    main()
