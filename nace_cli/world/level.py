"""Level files: a short ``key: value`` header, then ``map:`` and the ASCII art.

The format is described, with a complete example, in ``levels/README.md``. Loading a file gives
one frozen :class:`Level`; every problem is a :class:`LevelError` naming file, line and column.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Optional

from nace_cli.errors import LevelError
from nace_cli.world.objects import DEFAULT_LEGEND, TYPES_BY_NAME

MAX_ROWS = 60
MAX_COLS = 120
MAX_FILE_BYTES = 256 * 1024
MAX_VIEW = 30
LEVEL_SUFFIX = ".level"
UNKNOWN_GLYPH = "."
"""Reserved for cells the agent has never seen; no object may be drawn with it."""

ACTIONS = ("left", "right", "up", "down", "stay")
DIRECTIONS: dict[str, tuple[int, int]] = {
    "left": (0, -1), "right": (0, 1), "up": (-1, 0), "down": (1, 0), "stay": (0, 0),
}
_RELATIONS = {"above": (1, 0), "below": (-1, 0), "left-of": (0, 1), "right-of": (0, -1)}
_YES = {"yes": True, "true": True, "on": True, "no": False, "false": False, "off": False}


@dataclass(frozen=True)
class Objective:
    """A desired arrangement: ``first`` with ``second`` at offset ``(drow, dcol)`` from it."""

    text: str
    first: str
    second: str
    offset: tuple[int, int]


@dataclass(frozen=True)
class Level:
    """One level, as loaded from its file; the simulator never changes it."""

    name: str
    description: str
    rows: tuple[str, ...]
    legend: tuple[tuple[str, str], ...]
    """``(glyph, type name)`` for every object type: the defaults with this level's changes."""
    view: tuple[int, int] = (3, 2)
    """Cells the agent sees to the left and right, and up and down."""
    actions: tuple[str, ...] = ("left", "right", "up", "down")
    symmetric: bool = True
    """Movement is the same in every direction, so rules may be rotated."""
    action_independent: bool = True
    """Changes the agent does not cause happen whatever it does."""
    objective: Optional[Objective] = None
    episode_length: Optional[int] = None
    slippery: float = 0.0
    ends_when_gone: Optional[str] = None
    """The episode is complete once no object of this type is left."""
    source: str = field(default="", compare=False)

    @property
    def height(self) -> int:
        return len(self.rows)

    @property
    def width(self) -> int:
        return len(self.rows[0])

    def glyph_of(self, type_name: str) -> str:
        for glyph, name in self.legend:
            if name == type_name:
                return glyph
        raise KeyError(type_name)

    def type_of(self, glyph: str) -> str:
        return dict(self.legend)[glyph]

    def object_names(self) -> list[str]:
        """Types present in the map, in reading order of first appearance."""
        legend = dict(self.legend)
        seen: dict[str, None] = {}
        for row in self.rows:
            for glyph in row:
                seen.setdefault(legend[glyph], None)
        return list(seen)


def shipped_levels_dir():
    """The folder of levels that ships with the package (or, in a source checkout, ``levels/``)."""
    try:
        return resources.files("nace_cli.levels")
    except ModuleNotFoundError:  # an editable install does not map the package data folder
        return Path(__file__).resolve().parents[2] / "levels"


def shipped_level_names() -> list[str]:
    return sorted(entry.name[: -len(LEVEL_SUFFIX)] for entry in shipped_levels_dir().iterdir()
                  if entry.name.endswith(LEVEL_SUFFIX))


def resolve_level(spec: str) -> Level:
    """Load ``spec`` as a path if one exists there, else as the name of a shipped level."""
    path = Path(spec)
    if path.exists() or any(sep in spec for sep in ("/", "\\")) or spec.endswith(LEVEL_SUFFIX):
        return load_level(path)
    entry = shipped_levels_dir() / (spec + LEVEL_SUFFIX)
    if not entry.is_file():
        names = ", ".join(shipped_level_names())
        raise LevelError(f"no level file or shipped level named '{spec}' (shipped: {names})")
    return parse_level(entry.read_text(encoding="utf-8"), source=spec)


def load_level(path: Path) -> Level:
    if not path.exists():
        raise LevelError("no such file", path)
    if path.is_dir():
        raise LevelError("is a directory, not a level file", path)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise LevelError(f"file is {size} bytes; level files are at most {MAX_FILE_BYTES}",
                             path)
        data = path.read_bytes()
    except OSError as error:
        raise LevelError(f"cannot read: {error.strerror}", path) from None
    if b"\0" in data:
        raise LevelError("binary file, not a level", path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise LevelError("not UTF-8 text", path, line) from None
    return parse_level(text, source=str(path))


def parse_level(text: str, source: str = "<level>") -> Level:
    """Parse the text of a level file."""
    lines = text.splitlines()
    if not any(line.strip() for line in lines):
        raise LevelError("empty file", source)
    header: dict[str, tuple[int, str]] = {}
    legend = dict(DEFAULT_LEGEND)
    map_line = None
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line == "map:":
            map_line = number
            break
        key, colon, value = line.partition(":")
        key = key.strip().lower()
        if not colon or not key:
            raise LevelError(f"expected 'key: value' or 'map:', got {line[:40]!r}", source,
                             number, 1)
        if key == "legend":
            _parse_legend_entry(value, legend, source, number, raw.index(":") + 2)
        elif key in _HEADER_KEYS:
            if key in header:
                raise LevelError(f"'{key}' given twice", source, number, 1)
            header[key] = (number, value.strip())
        else:
            raise LevelError(f"unknown header key '{key}' (known: {', '.join(_HEADER_KEYS)}, "
                             "legend)", source, number, 1)
    if map_line is None:
        raise LevelError("no 'map:' line; the ASCII art follows a line 'map:'", source)
    rows, first_row_line = _map_rows(lines, map_line, source)
    _check_glyphs(rows, first_row_line, legend, source)
    settings = _parse_header(header, legend, source)
    return Level(rows=tuple(rows), legend=tuple(sorted(legend.items())), source=source,
                 **settings)


def _parse_legend_entry(value: str, legend: dict[str, str], source: str, number: int,
                        column: int) -> None:
    glyph, equals, name = value.strip().partition("=")
    glyph, name = glyph.strip() or (" " if equals and glyph else ""), name.strip().lower()
    if not equals or len(glyph) != 1:
        raise LevelError("legend entries read 'legend: G = type', G one character", source,
                         number, column)
    if glyph == UNKNOWN_GLYPH:
        raise LevelError(f"'{UNKNOWN_GLYPH}' is reserved for unseen cells", source, number,
                         column)
    if name not in TYPES_BY_NAME:
        raise LevelError(f"unknown object type '{name}' (known: {', '.join(TYPES_BY_NAME)})",
                         source, number, column)
    if legend.get(glyph, name) != name:  # else that type would have no glyph left to be drawn
        raise LevelError(f"'{glyph}' already stands for {legend[glyph]}; give that type "
                         "another glyph first", source, number, column)
    for other, other_name in list(legend.items()):
        if other_name == name:
            del legend[other]
    legend[glyph] = name


def _map_rows(lines: list[str], map_line: int, source: str) -> tuple[list[str], int]:
    art = [line.rstrip() for line in lines[map_line:]]
    start = 0
    while start < len(art) and not art[start]:
        start += 1
    while art and not art[-1]:
        art.pop()
    art = art[start:]
    if not art:
        raise LevelError("the map after 'map:' is empty", source, map_line)
    first_row_line = map_line + start + 1
    width = max(len(row) for row in art)
    if len(art) > MAX_ROWS or width > MAX_COLS:
        raise LevelError(f"map is {width} x {len(art)}; at most {MAX_COLS} x {MAX_ROWS} cells",
                         source, first_row_line)
    return [row.ljust(width) for row in art], first_row_line


def _check_glyphs(rows: list[str], first_row_line: int, legend: dict[str, str],
                  source: str) -> None:
    agent_at = None
    for r, row in enumerate(rows):
        for c, glyph in enumerate(row):
            if glyph not in legend:
                shown = repr(glyph) if glyph.isprintable() else f"U+{ord(glyph):04X}"
                raise LevelError(f"unknown glyph {shown} (add 'legend: {glyph} = TYPE')",
                                 source, first_row_line + r, c + 1)
            if TYPES_BY_NAME[legend[glyph]].agent:
                if agent_at is not None:
                    raise LevelError(f"a second agent; the first is at line {agent_at[0]}, "
                                     f"column {agent_at[1]}", source, first_row_line + r, c + 1)
                agent_at = (first_row_line + r, c + 1)
    if agent_at is None:
        agent = next(g for g, name in legend.items() if TYPES_BY_NAME[name].agent)
        raise LevelError(f"no agent '{agent}' in the map", source, first_row_line)


_HEADER_KEYS = ("name", "description", "view", "actions", "symmetric", "action-independent",
                "objective", "episode-length", "slippery", "ends-when-gone")


def _parse_header(header: dict[str, tuple[int, str]], legend: dict[str, str],
                  source: str) -> dict:
    def fail(key: str, message: str):
        raise LevelError(f"{key}: {message}", source, header[key][0], 1)

    settings: dict = {"name": Path(source).name.removesuffix(LEVEL_SUFFIX), "description": ""}
    for key, (_, value) in header.items():
        if key == "name":
            if not value or len(value) > 60:
                fail(key, "give a name of 1 to 60 characters")
            settings["name"] = value
        elif key == "description":
            settings["description"] = value
        elif key == "view":
            parts = value.split()
            if len(parts) != 2 or not all(p.isdigit() for p in parts):
                fail(key, f"expected two whole numbers 'SIDEWAYS UPDOWN', got {value!r}")
            view = (int(parts[0]), int(parts[1]))
            if max(view) > MAX_VIEW:
                fail(key, f"at most {MAX_VIEW} cells each way")
            settings["view"] = view
        elif key == "actions":
            actions = tuple(value.lower().replace(",", " ").split())
            unknown = [a for a in actions if a not in ACTIONS]
            if not actions or unknown or len(set(actions)) != len(actions):
                fail(key, f"expected distinct actions out of {' '.join(ACTIONS)}, got {value!r}")
            settings["actions"] = actions
        elif key in ("symmetric", "action-independent"):
            if value.lower() not in _YES:
                fail(key, f"expected yes or no, got {value!r}")
            settings[key.replace("-", "_")] = _YES[value.lower()]
        elif key == "episode-length":
            if not value.isdigit() or not 0 < int(value) <= 10**7:
                fail(key, f"expected a whole number of steps from 1 to 10000000, got {value!r}")
            settings["episode_length"] = int(value)
        elif key == "slippery":
            try:
                probability = float(value)
            except ValueError:
                probability = -1.0
            if not 0.0 <= probability <= 1.0:
                fail(key, f"expected a probability from 0 to 1, got {value!r}")
            settings["slippery"] = probability
        elif key == "objective":
            words = value.lower().split()  # type names may hold spaces: "placed box"
            relation = next((w for w in words if w in _RELATIONS), None)
            if relation is None:
                fail(key, "expected 'TYPE above|below|left-of|right-of TYPE'")
            at = words.index(relation)
            first, second = " ".join(words[:at]), " ".join(words[at + 1:])
            for name in (first, second):
                if name not in TYPES_BY_NAME:
                    fail(key, f"unknown object type '{name}'")
            settings["objective"] = Objective(value, first, second, _RELATIONS[relation])
        elif key == "ends-when-gone":
            name = value.lower()
            if name not in TYPES_BY_NAME:
                fail(key, f"unknown object type '{name}'")
            settings["ends_when_gone"] = name
    return settings
