"""What `nace run` shows: pure functions from a snapshot of the loop to Rich renderables or
plain text. The loop decides when to draw."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Optional, Sequence

from rich.console import Group, RenderableType
from rich.table import Table
from rich.text import Text

from nace_cli.render import map_text

ARROWS = {"left": "←", "right": "→", "up": "↑", "down": "↓", "stay": "·"}


@dataclass(frozen=True)
class RunSnapshot:
    level: str
    step: int
    score: int
    value_names: tuple[str, ...]
    values: tuple[int, ...]
    behaviour: str
    plan: tuple[str, ...]
    rules: int
    steps_per_second: float
    world: tuple[str, ...]
    belief: tuple[str, ...]
    predicted: tuple[str, ...]
    legend: Mapping[str, str]
    events: tuple[str, ...] = ()


def plan_arrows(plan: Sequence[str], most: int = 30) -> str:
    arrows = "".join(ARROWS.get(action, "?") for action in plan[:most])
    return arrows + ("…" if len(plan) > most else "")


def header_line(snapshot: RunSnapshot) -> str:
    inventory = " ".join(f"{name} {value}" for name, value in
                         zip(snapshot.value_names[1:], snapshot.values[1:]))
    return (f"{snapshot.level}  step {snapshot.step}  score {snapshot.score}"
            + (f"  {inventory}" if inventory else "")
            + f"  {snapshot.behaviour}  plan {plan_arrows(snapshot.plan) or '-'}"
            + f"  rules {snapshot.rules}  {snapshot.steps_per_second:.0f} steps/s")


def run_frame(snapshot: RunSnapshot) -> RenderableType:
    """The header, then the world, the agent's map and the end of its plan side by side."""
    maps = Table.grid(padding=(0, 3))
    for _ in range(3):
        maps.add_column(no_wrap=True)
    maps.add_row(Text("world", "bold"), Text("agent's map", "bold"), Text("plan ends in", "bold"))
    maps.add_row(map_text(snapshot.world, snapshot.legend), map_text(snapshot.belief, snapshot.legend),
                 map_text(snapshot.predicted, snapshot.legend))
    parts: list[RenderableType] = [Text(header_line(snapshot), "bold"), maps]
    if snapshot.events:
        parts.append(Text("events: " + ", ".join(snapshot.events), "italic"))
    return Group(*parts)


def plain_frame(snapshot: RunSnapshot) -> str:
    """The same frame as plain text, for output that is not a terminal."""
    width = max((len(row) for row in snapshot.world), default=0)
    lines = [header_line(snapshot)]
    for world, belief, predicted in zip(snapshot.world, snapshot.belief, snapshot.predicted):
        lines.append(f"{world:<{width}}   {belief:<{width}}   {predicted}")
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
