"""Level generators: new maps of every shipped kind, for judging the agent on maps it was
never tuned on.

``generate(kind, width, height, seed, **counts)`` gives the text of a level file. The same
arguments give the same bytes on every machine (Python's own ``random.Random``, whose integer
draws are stable across versions). Every map is solvable: its structure is laid out so that
a gain can be reached (a lane to push a ball or a box along, a key outside the rooms), and the
breadth-first search over the simulator's own states (``world/search.py``) then confirms a
gain within :data:`SOLVE_HORIZON` steps. Maps that fail are drawn again from the same seed's
stream; parameters no map can meet are a :class:`LevelError`.

Each kind is a :class:`Kind`: its counts with their defaults, the header lines its levels
need, and a function that lays out its objects on a :class:`Canvas` of walls and free floor.
"""

from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass, field
from typing import Callable, Optional

from nace_cli.errors import LevelError
from nace_cli.world.level import MAX_COLS, MAX_ROWS, parse_level
from nace_cli.world.objects import TYPES_BY_NAME

Pos = tuple[int, int]
STEPS = ((0, 1), (1, 0), (0, -1), (-1, 0))
ATTEMPTS = 40
"""Maps drawn per request before its parameters are taken to be impossible."""
SOLVE_HORIZON = 100
SOLVE_STATES = 60_000


class Canvas:
    """A map being laid out: type names per cell, the cells kept clear, and the drawing."""

    def __init__(self, width: int, height: int, rng: random.Random) -> None:
        self.width, self.height, self.rng = width, height, rng
        self.cells = [["free"] * width for _ in range(height)]
        self.kept: set[Pos] = set()
        """Cells that must stay free floor: lanes, the cell in front of a door."""
        self.detours: set[str] = set()
        """Types the agent may cross but must be able to go round (electric fences)."""
        for r in range(height):
            for c in range(width):
                if r in (0, height - 1) or c in (0, width - 1):
                    self.cells[r][c] = "wall"

    def __getitem__(self, pos: Pos) -> str:
        return self.cells[pos[0]][pos[1]]

    def __setitem__(self, pos: Pos, name: str) -> None:
        self.cells[pos[0]][pos[1]] = name

    def inside(self, pos: Pos) -> bool:
        return 0 < pos[0] < self.height - 1 and 0 < pos[1] < self.width - 1

    def free_cells(self, where: Optional[Callable[[Pos], bool]] = None) -> list[Pos]:
        return [(r, c) for r in range(self.height) for c in range(self.width)
                if self.cells[r][c] == "free" and (r, c) not in self.kept
                and (where is None or where((r, c)))]

    def passable(self, pos: Pos) -> bool:
        """The agent can stand here: free floor, or something it walks onto (a door, with a
        key), unless it is to be gone round."""
        name = self[pos]
        kind = TYPES_BY_NAME[name]
        return (kind.free or kind.agent or kind.enterable) and name not in self.detours

    def connected(self) -> bool:
        """Every cell the agent can stand on is reachable from every other."""
        cells = [(r, c) for r in range(self.height) for c in range(self.width)
                 if self.passable((r, c))]
        if not cells:
            return False
        seen = {cells[0]}
        queue = deque([cells[0]])
        while queue:
            r, c = queue.popleft()
            for dr, dc in STEPS:
                nxt = (r + dr, c + dc)
                if (0 <= nxt[0] < self.height and 0 <= nxt[1] < self.width
                        and nxt not in seen and self.passable(nxt)):
                    seen.add(nxt)
                    queue.append(nxt)
        return len(seen) == len(cells)

    def place(self, name: str, count: int,
              where: Optional[Callable[[Pos], bool]] = None) -> list[Pos]:
        """Put ``count`` objects on random free cells (``where`` holds), each where it leaves
        the map connected; raises :class:`Unplaceable` when there is no such cell."""
        placed = []
        for _ in range(count):
            options = self.free_cells(where)
            self.rng.shuffle(options)
            for pos in options:
                self[pos] = name
                if self.connected():
                    placed.append(pos)
                    break
                self[pos] = "free"
            else:
                raise Unplaceable(name)
        return placed

    def scatter(self, name: str, count: int, longest: int = 3,
                where: Optional[Callable[[Pos], bool]] = None) -> None:
        """Draw ``count`` cells of ``name`` inside the border as short straight segments (up
        to ``longest`` cells), each keeping the map connected; stops early where none fits."""
        left = count
        tries = 0
        while left > 0 and tries < 20 * count:
            tries += 1
            options = self.free_cells(lambda p: self.inside(p) and (where is None or where(p)))
            if not options:
                return
            r, c = self.rng.choice(options)
            dr, dc = self.rng.choice(STEPS)
            for k in range(min(left, self.rng.randint(1, longest))):
                pos = (r + k * dr, c + k * dc)
                if (not self.inside(pos) or self[pos] != "free" or pos in self.kept
                        or (where is not None and not where(pos))):
                    break
                self[pos] = name
                if not self.connected():
                    self[pos] = "free"
                    break
                left -= 1

    def lane(self, length: int) -> Optional[tuple[Pos, Pos]]:
        """A straight run of ``length`` free cells inside the border, kept clear: gives its
        first cell and the direction along it, or None if there is none."""
        starts = self.free_cells(self.inside)
        self.rng.shuffle(starts)
        for start in starts:
            directions = list(STEPS)
            self.rng.shuffle(directions)
            for dr, dc in directions:
                cells = [(start[0] + k * dr, start[1] + k * dc) for k in range(length)]
                if all(self.inside(p) and self[p] == "free" and p not in self.kept
                       for p in cells):
                    self.kept.update(cells)
                    return start, (dr, dc)
        return None

    def rows(self, glyph_of: dict[str, str]) -> list[str]:
        return ["".join(glyph_of[name] for name in row) for row in self.cells]


class Unplaceable(Exception):
    """This draw of the map has no room left for an object; the next draw may."""


@dataclass(frozen=True)
class Kind:
    """One kind of level the generators make."""

    name: str
    summary: str
    lay_out: Callable[[Canvas, dict[str, int]], None]
    counts: dict[str, Callable[[int], int]] = field(default_factory=dict)
    """Kind-specific counts, each with its default as a function of the inside area."""
    header: tuple[str, ...] = ()
    smallest: tuple[int, int] = (7, 5)
    """Least width and height."""
    wall_share: float = 1 / 12
    """Default scattered walls per cell inside the border."""
    own_walls: bool = False
    """The layout scatters the walls itself (outside the rooms, off the ball's way)."""


def _lay_food(canvas: Canvas, counts: dict[str, int]) -> None:
    canvas.place("food", counts["foods"])
    canvas.place("agent", 1)


def _lay_food_with_cat(canvas: Canvas, counts: dict[str, int]) -> None:
    # A cat walks up and down: it starts where it has room to.
    def roomy(pos: Pos) -> bool:
        return any(canvas[(pos[0] + dr, pos[1])] == "free" for dr in (-1, 1))

    for _ in range(counts["cats"]):
        canvas.place(canvas.rng.choice(("cat", "cat up")), 1, roomy)
    canvas.place("food", counts["foods"])
    canvas.place("agent", 1)


def _lay_cup(canvas: Canvas, counts: dict[str, int]) -> None:
    def open_above(pos: Pos) -> bool:
        above = (pos[0] - 1, pos[1])
        return canvas.inside(above) and canvas[above] == "free" and above not in canvas.kept

    (table,) = canvas.place("table", 1, open_above)
    canvas.kept.add((table[0] - 1, table[1]))
    canvas.place("cup", 1, canvas.inside)
    canvas.place("agent", 1)


def _lay_keys_and_doors(canvas: Canvas, counts: dict[str, int]) -> None:
    """Rooms along one side, one above another, each closed by a door and holding
    batteries (some rooms more than others); the keys lie outside."""
    doors, batteries = counts["doors"], counts["batteries"]
    inside_rows = canvas.height - 2
    if 2 * doors - 1 > inside_rows:
        raise LevelError(f"{doors} doors need a height of at least {2 * doors + 1}")
    depth = max(2, (canvas.width - 2) // 3)
    right = canvas.rng.random() < 0.5
    wall_col = canvas.width - 2 - depth if right else depth + 1
    room_cols = range(wall_col + 1, canvas.width - 1) if right else range(1, wall_col)
    outside = (lambda p: p[1] < wall_col) if right else (lambda p: p[1] > wall_col)
    front = -1 if right else 1
    for r in range(1, canvas.height - 1):
        canvas[(r, wall_col)] = "wall"
    bands = _split(inside_rows - (doors - 1), doors)
    row = 1
    rooms = []
    for height in bands:
        cells = [(r, c) for r in range(row, row + height) for c in room_cols]
        rooms.append(cells)
        door_row = canvas.rng.randrange(row, row + height)
        canvas[(door_row, wall_col)] = "door"
        canvas.kept.add((door_row, wall_col + front))
        row += height
        if row < canvas.height - 1:
            for c in room_cols:
                canvas[(row, c)] = "wall"
            row += 1
    shares = [1] * doors if batteries >= doors else [0] * doors
    for _ in range(batteries - sum(shares)):
        shares[canvas.rng.randrange(doors)] += 1
    for cells, share in zip(rooms, shares):
        if share > len(cells):
            raise Unplaceable("battery")
        for pos in canvas.rng.sample(cells, share):
            canvas[pos] = "battery"
    canvas.scatter("wall", counts["walls"], where=outside)
    canvas.place("key", counts["keys"], outside)
    canvas.place("agent", 1, outside)


def _split(total: int, parts: int) -> list[int]:
    return [total // parts + (1 if k < total % parts else 0) for k in range(parts)]


def _lay_pong(canvas: Canvas, counts: dict[str, int]) -> None:
    """Two wall columns on the left, the right column open, the ball rolling in from it."""
    for r in range(canvas.height):
        canvas[(r, 1)] = "wall"
        if 0 < r < canvas.height - 1:
            canvas[(r, canvas.width - 1)] = "free"
    ball_row = canvas.rng.randrange(1, canvas.height - 1)
    canvas[(ball_row, canvas.width - 1)] = "pong ball"
    canvas.kept.update((ball_row, c) for c in range(2, canvas.width - 1))
    canvas.kept.update((r, c) for r in range(canvas.height) for c in (2, 3))
    agent_row = canvas.rng.randrange(1, canvas.height - 1)
    canvas.kept.discard((agent_row, 2))
    canvas[(agent_row, 2)] = "agent"
    canvas.scatter("wall", counts["walls"], longest=1)


def _lay_eggs(canvas: Canvas, counts: dict[str, int]) -> None:
    canvas.place("chicken", counts["chickens"], canvas.inside)
    canvas.place("egg", counts["eggs"], canvas.inside)
    canvas.place("agent", 1)


def _lay_pushed(thing: str, into: str, canvas: Canvas, count: int, targets: int) -> None:
    """``targets`` cells of ``into``, each with a ``thing`` in line with it and the cell
    behind the thing free, all kept clear: pushing it straight on reaches the target. The
    other things lie anywhere inside."""
    for _ in range(targets):
        span = canvas.rng.randint(3, max(3, min(6, min(canvas.width, canvas.height) - 2)))
        found = canvas.lane(span)
        if found is None:
            raise Unplaceable(into)
        (r, c), (dr, dc) = found
        canvas[(r, c)] = into
        at = span - 2 if span > 3 else 1
        canvas[(r + at * dr, c + at * dc)] = thing
        canvas.kept.discard((r + at * dr, c + at * dc))
    canvas.place(thing, count - targets, canvas.inside)
    canvas.place("agent", 1)


def _lay_soccer(canvas: Canvas, counts: dict[str, int]) -> None:
    _lay_pushed("ball", "goal", canvas, counts["balls"], 1)


def _lay_sokoban(canvas: Canvas, counts: dict[str, int]) -> None:
    # Every box has its target in line; other boxes may still block each other's lanes.
    _lay_pushed("box", "target", canvas, counts["boxes"], counts["boxes"])


def _lay_fences(canvas: Canvas, counts: dict[str, int]) -> None:
    # Fences are drawn like walls, keeping every cell reachable without crossing one: a
    # fence is a shortcut for a point, never the only way.
    canvas.detours.add("fence")
    canvas.scatter("fence", counts["fences"], longest=4)
    canvas.place("food", counts["foods"])
    canvas.place("agent", 1)


KINDS: dict[str, Kind] = {kind.name: kind for kind in (
    Kind("food", "food on a field with walls", _lay_food, {"foods": lambda area: 1}),
    Kind("cup-on-table", "a cup to swap into place above a table", _lay_cup,
         header=("objective: cup above table",)),
    Kind("keys-and-doors", "keys outside, batteries in rooms closed by doors",
         _lay_keys_and_doors,
         {"keys": lambda area: 2, "doors": lambda area: 2, "batteries": lambda area: 3},
         smallest=(9, 5), own_walls=True),
    Kind("food-with-cat", "food, and cats walking up and down", _lay_food_with_cat,
         {"cats": lambda area: max(1, area // 100), "foods": lambda area: 1}),
    Kind("pong", "a ball rolling in from the open right side, to catch moving up and down",
         _lay_pong, header=("view: 4 3", "actions: up down stay", "symmetric: no"),
         smallest=(8, 5), wall_share=1 / 30, own_walls=True),
    Kind("egg-delivery", "eggs in nests, to bring to the chickens", _lay_eggs,
         {"eggs": lambda area: 2 + area // 40, "chickens": lambda area: 1}),
    Kind("soccer", "balls to push into a goal", _lay_soccer,
         {"balls": lambda area: 2 + area // 50}),
    Kind("electric-fences", "food behind electric fences that cost a point to cross",
         _lay_fences, {"fences": lambda area: area * 3 // 10, "foods": lambda area: 1},
         wall_share=1 / 20),
    Kind("sokoban", "boxes to push onto their targets", _lay_sokoban,
         {"boxes": lambda area: 1 + area // 40},
         header=("episode-length: 300", "ends-when-gone: box")),
)}
NEEDED = ("foods", "keys", "balls", "boxes", "eggs", "chickens", "batteries", "doors")
"""Counts that cannot be 0: without one of these a map has no gain to be had."""


def generate(kind: str, width: int = 12, height: int = 7, seed: int = 1,
             **counts: Optional[int]) -> str:
    """The text of a generated level file of ``kind``; a count left None takes its default.
    Impossible parameters are a one-line :class:`LevelError`."""
    if kind not in KINDS:
        raise LevelError(f"no level kind '{kind}' (kinds: {', '.join(KINDS)})")
    spec = KINDS[kind]
    given = {name: value for name, value in counts.items() if value is not None}
    unknown = [name for name in given if name != "walls" and name not in spec.counts]
    if unknown:
        takes = ", ".join(("walls",) + tuple(spec.counts))
        raise LevelError(f"{kind} levels take no {unknown[0]} (they take: {takes})")
    least_w, least_h = spec.smallest
    if not (least_w <= width <= MAX_COLS and least_h <= height <= MAX_ROWS):
        raise LevelError(f"{kind} levels are {least_w} to {MAX_COLS} wide and {least_h} to "
                         f"{MAX_ROWS} high; asked for {width} x {height}")
    negative = [name for name, value in given.items() if value < 0]
    if negative:
        raise LevelError(f"{negative[0]} must be 0 or more")
    area = (width - 2) * (height - 2)
    chosen = {name: default(area) for name, default in spec.counts.items()}
    chosen["walls"] = int(area * spec.wall_share)
    chosen.update(given)
    for name in NEEDED:
        if name in chosen and chosen[name] < 1:
            raise LevelError(f"{kind} levels need at least one of {name}: none could be solved")
    objects = sum(value for name, value in chosen.items() if name != "walls")
    if objects + 1 > area // 2:
        raise LevelError(f"{objects} objects do not fit in a {width} x {height} {kind} level "
                         f"(at most {area // 2 - 1})")
    rng = random.Random(f"{kind} {width} {height} {seed}")
    command = _command(kind, width, height, seed, given)
    for _ in range(ATTEMPTS):
        canvas = Canvas(width, height, rng)
        try:
            spec.lay_out(canvas, chosen)
        except Unplaceable:
            continue
        if chosen["walls"] and not spec.own_walls:
            canvas.scatter("wall", chosen["walls"])
        text = _level_text(spec, canvas, command, _name(kind, width, height, seed, given))
        if _solvable(text):
            return text
    raise LevelError(f"could not lay out a solvable {kind} level of {width} x {height} with "
                     f"{_counts_text(chosen)}; try fewer objects or a larger map")


def _command(kind: str, width: int, height: int, seed: int, given: dict[str, int]) -> str:
    options = "".join(f" --{name} {value}" for name, value in sorted(given.items()))
    return f"nace generate {kind} --width {width} --height {height} --seed {seed}{options}"


def _name(kind: str, width: int, height: int, seed: int, given: dict[str, int]) -> str:
    counts = "".join(f"-{name}{value}" for name, value in sorted(given.items()))
    return f"{kind}-{width}x{height}-s{seed}{counts}"


def _counts_text(counts: dict[str, int]) -> str:
    return ", ".join(f"{value} {name}" for name, value in sorted(counts.items()))


def _level_text(kind: Kind, canvas: Canvas, command: str, name: str) -> str:
    glyph_of = {type_.name: type_.glyph for type_ in TYPES_BY_NAME.values()}
    lines = [f"name: {name}", f"description: Generated: {kind.summary}.", f"# {command}",
             *kind.header, "map:", *canvas.rows(glyph_of)]
    return "\n".join(lines) + "\n"


def _solvable(text: str) -> bool:
    from nace_cli.world.search import shortest_gain  # both need numpy, which the
    from nace_cli.world.simulator import GridWorld  # command's help does not

    world = GridWorld(parse_level(text))
    world.reset(0)
    return bool(shortest_gain(world, SOLVE_HORIZON, SOLVE_STATES).plan)
