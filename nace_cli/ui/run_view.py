"""What `nace run` and `nace step` show: pure functions from a snapshot of the run to Rich
renderables or plain text. The loop decides when to draw and what the snapshot holds.

The live frame is, top to bottom: a header, three maps side by side (the world, the agent's
map, and a predicted state: the end of the plan, a step of it, or an imagined action), the
legend of the glyphs present, the rules, the event log, and the keys. When the terminal is too
small, the rules go first, then the legend, then most of the log; when it is too narrow, the
predicted map goes first, then the world.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Optional, Sequence

from rich.console import Group, RenderableType
from rich.table import Table
from rich.text import Text

from nace_cli.ui.render import belief_text, keys_text, map_text, style_of

ARROWS = {"left": "←", "right": "→", "up": "↑", "down": "↓", "stay": "·"}
MAP_GAP = 3
LOG_LINES = 5
"""Event log lines shown when there is room; one when there is not."""
RULES_MIN_LINES = 4
"""A rules panel shorter than this (its title included) is not worth showing."""
MARKS = {"new": ("+", "bold green"), "confirmed": ("=", "cyan"),
         "contradicted": ("✗", "bold red"), "": (" ", "")}
"""How a rule changed in the last step: its sign in the rules panel, and its style."""


@dataclass(frozen=True)
class RuleLine:
    """One rule as the rules panel lists it."""

    text: str
    """The rule in the paper's notation."""
    frequency: float
    confidence: float
    mark: str = ""
    """What the last step did to it: 'new', 'confirmed', 'contradicted' or ''."""


@dataclass(frozen=True)
class RunSnapshot:
    """Everything a frame shows, filled in by the loop; rendering computes nothing."""

    level: str
    step: int
    score: int
    value_names: tuple[str, ...]
    values: tuple[int, ...]
    behaviour: str
    """What the agent does next (or did, in a plain frame): ACHIEVE, CURIOUS, ..."""
    plan: tuple[str, ...]
    rules: int
    steps_per_second: float
    world: tuple[str, ...]
    belief: tuple[str, ...]
    predicted: tuple[str, ...]
    legend: Mapping[str, str]
    """Glyph -> object type name, for colours and the legend line."""
    events: tuple[str, ...] = ()
    """What the world reported in the last step."""
    episode: int = 1
    timesteps: Optional[int] = None
    """Environment timesteps so far, where they differ from the steps (MiniGrid turns)."""
    certainty: Optional[float] = None
    """How sure the agent is of the next step's outcome."""
    window: Optional[tuple[int, int, int, int]] = None
    """The agent's view as ``(top, left, height, width)`` on the map, highlighted in its map."""
    predicted_title: str = "plan ends in"
    value_labels: Mapping[tuple[str, int], str] = field(default_factory=dict)
    """What a value means where it is a code: ``(name, value) -> label``."""
    rule_lines: tuple[RuleLine, ...] = ()
    log: tuple[str, ...] = ()
    """The latest event log lines, oldest first."""
    message: str = ""
    bindings: tuple[tuple[str, str], ...] = ()
    """Keys and what they do, for the help line; empty when no keys are read."""


def action_mark(action: str) -> str:
    """An action in a plan: its arrow; an action done facing a way (``drop-left``) its verb's
    initial before the arrow (``d←``); any other its first letter."""
    if action in ARROWS:
        return ARROWS[action]
    verb, dash, way = action.rpartition("-")
    if dash and verb and way in ARROWS:
        return verb[0] + ARROWS[way]
    return action[:1] or "?"


def plan_arrows(plan: Sequence[str], most: int = 40) -> str:
    arrows = "".join(action_mark(action) for action in plan[:most])
    return arrows + ("…" if len(plan) > most else "")


def header_line(snapshot: RunSnapshot) -> str:
    """The header as one line of plain text."""
    return header(snapshot).plain.replace("\n", "  ")


def value_text(snapshot: RunSnapshot, name: str, value: int) -> str:
    """A value as a person reads it: its label where it is a code, else the number."""
    return snapshot.value_labels.get((name, value), str(value))


def header(snapshot: RunSnapshot) -> Text:
    """Level, step, score, inventory, behaviour, certainty, plan, rules and speed."""
    text = Text(no_wrap=True, overflow="ellipsis")
    text.append(snapshot.level, "bold")
    text.append("  step ", "dim")
    text.append(str(snapshot.step), "bold")
    if snapshot.timesteps is not None and snapshot.timesteps != snapshot.step:
        text.append(f" ({snapshot.timesteps} timesteps)", "dim")
    if snapshot.episode > 1:
        text.append("  episode ", "dim")
        text.append(str(snapshot.episode), "bold")
    for name, value in zip(snapshot.value_names, (snapshot.score,) + snapshot.values[1:]):
        text.append(f"  {name} ", "dim")
        text.append(value_text(snapshot, name, value), "bold")
    text.append("  ")
    text.append(snapshot.behaviour, "bold reverse")
    if snapshot.certainty is not None:
        text.append("  certainty ", "dim")
        text.append(f"{snapshot.certainty:.2f}")
    text.append("  rules ", "dim")
    text.append(str(snapshot.rules))
    text.append(f"  {snapshot.steps_per_second:.0f} steps/s", "dim")
    text.append("\nplan ", "dim")
    text.append(plan_arrows(snapshot.plan) or "-", "bold cyan")
    if len(snapshot.plan) > 1:
        text.append(f"  ({len(snapshot.plan)} steps)", "dim")
    return text


def _map_width(rows: Sequence[str]) -> int:
    return max((len(row) for row in rows), default=0)


def shown_maps(snapshot: RunSnapshot, width: Optional[int]) -> list[str]:
    """Which of 'world', 'belief' and 'predicted' fit side by side in ``width`` columns, in
    the order drawn; the agent's map is the last to go."""
    columns = {"world": max(_map_width(snapshot.world), len("world")),
               "belief": max(_map_width(snapshot.belief), len("agent's map")),
               "predicted": max(_map_width(snapshot.predicted), len(snapshot.predicted_title))}
    for chosen in (["world", "belief", "predicted"], ["world", "belief"], ["belief"]):
        needed = sum(columns[name] for name in chosen) + MAP_GAP * (len(chosen) - 1)
        if width is None or needed <= width:
            return chosen
    return ["belief"]


def maps_row(snapshot: RunSnapshot, width: Optional[int] = None) -> Table:
    """The maps that fit, each under its title."""
    chosen = shown_maps(snapshot, width)
    grid = Table.grid(padding=(0, MAP_GAP))
    titles, maps = [], []
    for name in chosen:
        grid.add_column(no_wrap=True)
        if name == "world":
            titles.append(Text("world", "bold"))
            maps.append(map_text(snapshot.world, snapshot.legend))
        elif name == "belief":
            titles.append(Text("agent's map", "bold"))
            maps.append(belief_text(snapshot.belief, snapshot.legend, snapshot.window))
        else:
            titles.append(Text(snapshot.predicted_title, "bold"))
            maps.append(belief_text(snapshot.predicted, snapshot.legend, None))
    grid.add_row(*titles)
    grid.add_row(*maps)
    return grid


def legend_line(snapshot: RunSnapshot) -> Text:
    """Each glyph present in the maps, in its colour, with its object type."""
    present = set("".join(snapshot.world)) | set("".join(snapshot.belief)) | \
        set("".join(snapshot.predicted))
    text = Text(no_wrap=True, overflow="ellipsis")
    for glyph, name in sorted(snapshot.legend.items(), key=lambda item: item[1]):
        if glyph in present and glyph != " " and name != "free":
            if text:
                text.append("  ")
            text.append(glyph, style_of(name))
            text.append(f" {name}", "dim")
    if text:
        text.append("  ")
    text.append("·", style_of(None))
    text.append(" unknown", "dim")
    return text


def rule_text(line: RuleLine) -> Text:
    sign, style = MARKS.get(line.mark, MARKS[""])
    text = Text(no_wrap=True, overflow="ellipsis")
    text.append(f"{sign} ", style)
    text.append(line.text, style)
    text.append(f" ({line.frequency:.2f}, {line.confidence:.2f})", "dim")
    return text


def rules_panel(lines: Sequence[RuleLine], total: int, height: int) -> Group:
    """A title and as many rule lines as fit in ``height`` lines."""
    shown = list(lines[:max(height - 1, 0)])
    title = Text(no_wrap=True, overflow="ellipsis")
    title.append("rules", "bold")
    title.append(f"  {len(shown)} of {total}, changed in the last step first   ", "dim")
    for mark in ("new", "confirmed", "contradicted"):
        sign, style = MARKS[mark]
        title.append(f"{sign} {mark}  ", style)
    return Group(title, *(rule_text(line) for line in shown))


def log_text(lines: Sequence[str], most: int) -> Text:
    shown = list(lines)[-most:] if most > 0 else []
    if not shown:
        return Text("nothing has happened yet", "dim italic", no_wrap=True)
    return Text("\n".join(shown), no_wrap=True, overflow="ellipsis")


def live_frame(snapshot: RunSnapshot, width: Optional[int] = None,
               height: Optional[int] = None) -> RenderableType:
    """The whole live view, fitted to ``width`` x ``height`` (None: no limit)."""
    map_height = max(len(snapshot.belief), len(snapshot.world)) + 1
    bottom = int(bool(snapshot.message)) + int(bool(snapshot.bindings))
    if height is None:
        left = 2 + LOG_LINES + 30
    else:
        left = height - 2 - map_height - bottom
    log_lines = min(1, max(left, 0))
    left -= log_lines
    legend = left >= 1
    left -= int(legend)
    if left >= RULES_MIN_LINES + LOG_LINES - 1:
        log_lines, left = LOG_LINES, left - (LOG_LINES - 1)
    rule_height = min(left, 1 + len(snapshot.rule_lines)) if left >= RULES_MIN_LINES else 0
    parts: list[RenderableType] = [header(snapshot), maps_row(snapshot, width)]
    if legend:
        parts.append(legend_line(snapshot))
    if rule_height:
        parts.append(rules_panel(snapshot.rule_lines, snapshot.rules, rule_height))
    if log_lines:
        parts.append(log_text(snapshot.log, log_lines))
    if snapshot.message:
        parts.append(Text(snapshot.message, "yellow", no_wrap=True, overflow="ellipsis"))
    if snapshot.bindings:
        parts.append(keys_text(snapshot.bindings))
    return Group(*parts)


def rules_page(lines: Sequence[RuleLine], page: int, per_page: int,
               bindings: Sequence[tuple[str, str]] = ()) -> RenderableType:
    """One page of the full rules list."""
    per_page = max(per_page, 1)
    pages = max((len(lines) + per_page - 1) // per_page, 1)
    page = min(max(page, 0), pages - 1)
    first = page * per_page
    shown = lines[first:first + per_page]
    title = Text(f"rules {first + 1 if shown else 0}-{first + len(shown)} of {len(lines)}"
                 f"   page {page + 1} of {pages}", "bold", no_wrap=True)
    parts: list[RenderableType] = [title, *(rule_text(line) for line in shown)]
    if not shown:
        parts.append(Text("no rules yet", "dim italic"))
    if bindings:
        parts.append(keys_text(bindings))
    return Group(*parts)


def keys_screen(entries: Sequence[tuple[str, str]],
                bindings: Sequence[tuple[str, str]] = ()) -> RenderableType:
    """Every key and what it does."""
    table = Table(title="keys", title_justify="left", show_header=False, box=None)
    table.add_column(style="bold cyan", no_wrap=True)
    table.add_column()
    for keys, meaning in entries:
        table.add_row(keys, meaning)
    parts: list[RenderableType] = [table]
    if bindings:
        parts.append(keys_text(bindings))
    return Group(*parts)


def plain_frame(snapshot: RunSnapshot) -> str:
    """The header, the maps and the step's events as plain text, for output that is not a
    terminal: no escape codes, no colours."""
    width = max(_map_width(snapshot.world), len("world"))
    belief_width = max(_map_width(snapshot.belief), len("agent's map"))
    lines = [header_line(snapshot),
             f"{'world':<{width}}   {'agent' + chr(39) + 's map':<{belief_width}}   "
             f"{snapshot.predicted_title}"]
    for world, belief, predicted in zip(snapshot.world, snapshot.belief, snapshot.predicted):
        lines.append(f"{world:<{width}}   {belief:<{belief_width}}   {predicted}".rstrip())
    if snapshot.events:
        lines.append("events: " + ", ".join(snapshot.events))
    return "\n".join(lines) + "\n"


def summary_table(summary: Mapping[str, object], saved_to: Optional[str]) -> Table:
    table = Table(title="run summary", title_justify="left", show_header=False)
    table.add_column(style="bold")
    table.add_column()
    for key, value in summary.items():
        if isinstance(value, dict):
            value = ", ".join(f"{k} {v}" for k, v in value.items()) or "-"
        elif isinstance(value, float):
            value = f"{value:.2f}"
        table.add_row(key.replace("_", " "), str(value))
    if saved_to:
        table.add_row("knowledge saved to", saved_to)
    return table
