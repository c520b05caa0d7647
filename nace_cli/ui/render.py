"""Rich renderables for a grid world: the map coloured per object type, values, events and keys.

Every function here turns plain data (glyph rows, a legend of glyph -> object type name, numbers,
strings) into a renderable and looks at nothing else, so that a person's play screen and the
agent's live view draw the world alike. Nothing here steps a world or reads a key.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from itertools import groupby
from typing import Mapping, Optional, Sequence

from rich.console import Console, ConsoleOptions, Group, RenderableType, RenderResult
from rich.measure import Measurement
from rich.panel import Panel
from rich.style import Style
from rich.table import Table
from rich.text import Text

OBJECT_STYLES: dict[str, str] = {
    "free": "",
    "agent": "bold bright_white on blue",
    "wall": "grey62 on grey23",
    "food": "bold green",
    "battery": "bold yellow",
    "key": "bold bright_yellow",
    "door": "bold dark_orange on grey23",
    "fence": "bold bright_red",
    "trash": "yellow4",
    "cup": "bold bright_cyan",
    "table": "bold dark_orange3",
    "egg": "bold bright_white",
    "nest": "yellow",
    "chicken": "bold bright_magenta",
    "ball": "bold bright_white on grey35",
    "goal": "bold bright_green on dark_green",
    "pong ball": "bold orange1",
    "cat": "bold magenta",
    "cat up": "bold magenta",
    "box": "bold dark_orange",
    "target": "bold bright_blue",
    "placed box": "bold bright_green",
}
"""The fixed colour of each object type, by type name, wherever a world is drawn."""

UNKNOWN_STYLE = "grey42"
"""Glyphs outside the legend, such as the '.' of cells an agent has not seen yet."""


def style_of(type_name: Optional[str]) -> str:
    """The style of an object type; types without their own colour are drawn plain."""
    if type_name is None:
        return UNKNOWN_STYLE
    return OBJECT_STYLES.get(type_name, "")


def map_text(rows: Sequence[str], legend: Mapping[str, str]) -> Text:
    """The map as one block of text, each cell coloured by its object type.

    Rows are never wrapped: a map wider than the space given is cut at the right instead.
    """
    text = Text(no_wrap=True, overflow="crop", end="")
    for number, row in enumerate(rows):
        if number:
            text.append("\n")
        for glyph, run in groupby(row):  # one span per run of a glyph, not one per cell
            text.append(glyph * len(list(run)), style_of(legend.get(glyph)))
    return text


UNKNOWN_CELL = "·"
"""How a cell the agent has not seen is drawn in its map."""
UNSEEN = "."
"""The glyph the agent's map holds for such a cell."""
VIEW_BACKGROUND = "grey15"
"""The background of the cells in the agent's view, in its map."""


@functools.lru_cache(maxsize=512)
def _belief_style(type_name: Optional[str], in_view: bool) -> Style:
    base = Style.parse(style_of(type_name))
    if in_view:
        return base if base.bgcolor else base + Style(bgcolor=VIEW_BACKGROUND)
    return base + Style(dim=True)


def belief_text(rows: Sequence[str], legend: Mapping[str, str],
                window: Optional[tuple[int, int, int, int]]) -> Text:
    """An agent's map: unknown cells as a dim dot, the cells inside ``window`` (top, left,
    height, width) on a lit background, remembered cells outside it dimmed. Without a window
    (a predicted state) nothing is dimmed."""
    text = Text(no_wrap=True, overflow="crop", end="")
    for number, row in enumerate(rows):
        if number:
            text.append("\n")
        if window is None:
            segments = [(row, True)]
        else:
            top, left, height, width = window
            if top <= number < top + height:
                start, end = max(left, 0), max(left + width, 0)
                segments = [(row[:start], False), (row[start:end], True), (row[end:], False)]
            else:
                segments = [(row, False)]
        for segment, lit in segments:
            for glyph, run in groupby(segment):
                count = len(list(run))
                if glyph == UNSEEN:
                    text.append(UNKNOWN_CELL * count, style_of(None))
                else:
                    text.append(glyph * count, _belief_style(legend.get(glyph), lit))
    return text


def values_text(names: Sequence[str], values: Sequence[int], steps: int,
                episode_length: Optional[int] = None, reward: int = 0) -> Text:
    """One line: the step count, then each value by name; a non-zero last reward follows the
    first value (the score)."""
    text = Text(no_wrap=True, overflow="ellipsis")
    text.append("step ", "dim")
    text.append(str(steps), "bold")
    if episode_length is not None:
        text.append(f" of {episode_length}", "dim")
    for index, (name, value) in enumerate(zip(names, values)):
        text.append("   ")
        text.append(f"{name} ", "dim")
        text.append(str(value), "bold")
        if index == 0 and reward:
            text.append(f" ({reward:+d})", "bold green" if reward > 0 else "bold red")
    return text


def legend_table(entries: Sequence[tuple[str, str, str]]) -> Table:
    """A table of ``(glyph, type name, what it does)``, each glyph in its type's colour."""
    table = Table.grid(padding=(0, 1))
    table.add_column(no_wrap=True)
    table.add_column(no_wrap=True, style="bold")
    table.add_column(style="dim")
    for glyph, name, note in entries:
        table.add_row(Text(glyph, style_of(name)), name, note)
    return table


def events_text(lines: Sequence[str], empty: str = "nothing has happened yet") -> Text:
    """Recent events, oldest first, one a line."""
    if not lines:
        return Text(empty, "dim italic")
    return Text("\n".join(lines))


def keys_text(bindings: Sequence[tuple[str, str]]) -> Text:
    """A help line of ``(keys, what they do)`` pairs."""
    text = Text()
    for index, (keys, meaning) in enumerate(bindings):
        if index:
            text.append("  ·  ", "dim")
        text.append(keys, "bold cyan")
        text.append(f" {meaning}")
    return text


@dataclass(frozen=True)
class PlayView:
    """A snapshot of everything the play screen shows; the loop fills it in, nothing here
    computes it."""

    title: str
    rows: tuple[str, ...]
    legend: Mapping[str, str]
    """Glyph -> object type name, for colouring the map."""
    value_names: tuple[str, ...]
    values: tuple[int, ...]
    steps: int
    episode_length: Optional[int] = None
    reward: int = 0
    subtitle: str = ""
    key_entries: tuple[tuple[str, str, str], ...] = ()
    """What the legend box lists: ``(glyph, type name, what it does)``."""
    events: tuple[str, ...] = ()
    message: str = ""
    """A hint or notice for the person, such as the end of the episode."""
    message_style: str = "yellow"
    bindings: tuple[tuple[str, str], ...] = ()


class SideBySide:
    """Two renderables next to each other when the width allows, else one above the other."""

    def __init__(self, left: RenderableType, right: RenderableType, gap: int = 2,
                 min_right: int = 30) -> None:
        self.left, self.right, self.gap, self.min_right = left, right, gap, min_right

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        left_width = Measurement.get(console, options, self.left).maximum
        if left_width + self.gap + self.min_right <= options.max_width:
            grid = Table.grid(padding=(0, self.gap))
            grid.add_column(no_wrap=True, width=left_width)
            grid.add_column()
            grid.add_row(self.left, self.right)
            yield grid
        else:
            yield self.left
            yield self.right


def play_screen(view: PlayView) -> RenderableType:
    """The whole play screen: title, then the map beside the values, legend and recent events,
    then a message line and the keys."""
    header = Text(view.title, "bold")
    if view.subtitle:
        header.append(f"  {view.subtitle}", "dim")
    world = Panel(map_text(view.rows, view.legend), expand=False, padding=(0, 1),
                  title="map", title_align="left", border_style="grey50")
    side: list[RenderableType] = [
        values_text(view.value_names, view.values, view.steps, view.episode_length,
                    view.reward), Text("")]
    if view.key_entries:
        side += [legend_table(view.key_entries), Text("")]
    side += [Text("events", "dim"), events_text(view.events)]
    message = Text(view.message, view.message_style) if view.message else Text("")
    parts: list[RenderableType] = [header, SideBySide(world, Group(*side)), message]
    if view.bindings:
        parts.append(keys_text(view.bindings))
    return Group(*parts)
