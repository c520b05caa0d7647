"""``nace play``: a person plays a level in the terminal, one key per step.

The loop reads a key, turns it into an action or a command, steps the world and hands the
renderer a snapshot (:class:`nace_cli.ui.render.PlayView`); all drawing is in ``render.py``.
"""

from __future__ import annotations

import sys
from collections import deque
from typing import Optional, TextIO

from rich.console import Console
from rich.live import Live

from nace_cli.ui import render, terminal
from nace_cli.world.env import Observation
from nace_cli.world.level import Level
from nace_cli.world.objects import TYPES_BY_NAME
from nace_cli.world.simulator import GridWorld

MOVE_KEYS: dict[str, str] = {
    "up": "up", "w": "up", "down": "down", "s": "down",
    "left": "left", "a": "left", "right": "right", "d": "right", "space": "stay",
}
"""Key name (see ``terminal.read_key``) -> action."""
QUIT_KEYS = frozenset({"q", "ctrl-c", "ctrl-d"})
RESTART_KEYS = frozenset({"r"})
EVENTS_SHOWN = 6
IDLE_SECONDS = 0.25
"""How often the loop looks up from waiting for a key, to redraw after a terminal resize."""


class PlaySession:
    """One person playing one level: episodes, the last events and what to tell the person."""

    def __init__(self, level: Level, seed: int = 0, slippery: Optional[float] = None) -> None:
        self.level = level
        self.world = GridWorld(level, slippery=slippery)
        self.actions = self.world.spec.actions
        self.legend = dict(self.world.spec.glyph_names)
        self.episode = 1
        self.observation: Observation = self.world.reset(seed)
        self.events: deque[str] = deque(maxlen=EVENTS_SHOWN)
        self.message = ""
        self.message_style = "yellow"

    def press(self, key: str) -> bool:
        """Act on one key; False once the person wants to quit."""
        lowered = key.lower() if len(key) == 1 else key
        self.message, self.message_style = "", "yellow"
        if lowered in QUIT_KEYS:
            return False
        if lowered in RESTART_KEYS:
            self.restart()
        elif lowered in MOVE_KEYS:
            self.move(MOVE_KEYS[lowered])
        else:
            self.message = f"'{key}' does nothing here. {self.key_hint()}"
        return True

    def move(self, action: str) -> None:
        if self.observation.episode_end:
            self.message = "The episode is over: r plays a new one, q quits."
            return
        if action not in self.actions:
            shown = "waiting (space)" if action == "stay" else f"moving {action}"
            self.message = f"This level does not allow {shown}. {self.key_hint()}"
            return
        self.observation = self.world.step(action)
        for event in self.observation.events:
            self.events.append(f"step {self.world.steps}: {event}")
        if self.observation.episode_end:
            ended = "level complete" if "level complete" in self.observation.events else (
                "out of steps")
            self.message = (f"Episode over ({ended}), score {self.world.score}. "
                            "r plays a new one, q quits.")
            self.message_style = "bold green"

    def restart(self) -> None:
        """A new episode; the world's random generator runs on, so it differs from the last."""
        self.observation = self.world.reset()
        self.episode += 1
        self.events.clear()
        self.message, self.message_style = f"Episode {self.episode} started.", "cyan"

    def key_hint(self) -> str:
        moves = [name for name in ("up", "down", "left", "right") if name in self.actions]
        hint = "Keys: " + ", ".join(moves) + " (arrows or w/a/s/d)"
        if "stay" in self.actions:
            hint += ", space waits"
        return hint + ", r restarts, q quits."

    def bindings(self) -> tuple[tuple[str, str], ...]:
        arrows = {"up": "↑ w", "down": "↓ s", "left": "← a", "right": "→ d"}
        moves = " ".join(arrows[name] for name in arrows if name in self.actions)
        bindings = [(moves, "move")]
        if "stay" in self.actions:
            bindings.append(("space", "wait"))
        bindings += [("r", "restart"), ("q", "quit")]
        return tuple(bindings)

    def view(self) -> render.PlayView:
        level, world = self.level, self.world
        names = sorted((name for name in level.object_names() if name != "free"),
                       key=lambda name: not TYPES_BY_NAME[name].agent)
        entries = tuple((level.glyph_of(name), name,
                         "you" if TYPES_BY_NAME[name].agent else TYPES_BY_NAME[name].summary)
                        for name in names)
        subtitle = level.description
        if world.slippery:
            subtitle += f"  (slippery: {world.slippery:.0%} of moves are random)"
        return render.PlayView(
            title=f"{level.name}  episode {self.episode}", subtitle=subtitle,
            rows=tuple(world.render_rows()), legend=self.legend,
            value_names=world.spec.value_names, values=self.observation.values,
            steps=world.steps, episode_length=level.episode_length,
            reward=self.observation.reward, key_entries=entries, events=tuple(self.events),
            message=self.message, message_style=self.message_style, bindings=self.bindings())

    def summary(self) -> str:
        values = ", ".join(f"{name} {value}" for name, value in
                           zip(self.world.spec.value_names, self.observation.values))
        played = f" in episode {self.episode}" if self.episode > 1 else ""
        steps = self.world.steps
        return f"{self.level.name}: {steps} step{'' if steps == 1 else 's'}{played}, {values}"


def play_level(level: Level, seed: int = 0, slippery: Optional[float] = None, *,
               stdin: Optional[TextIO] = None, console: Optional[Console] = None) -> None:
    """Let a person play ``level`` in this terminal until they quit; then print one summary
    line. Raises NaceError when stdin or stdout is not an interactive terminal."""
    stdin = sys.stdin if stdin is None else stdin
    console = Console() if console is None else console
    terminal.require_terminal(stdin, console.file)
    session = PlaySession(level, seed=seed, slippery=slippery)
    try:
        with terminal.raw_keys(stdin) as fd, \
                Live(render.play_screen(session.view()), console=console, screen=True,
                     auto_refresh=False, redirect_stdout=False, redirect_stderr=False) as live:
            size = console.size
            while True:
                try:
                    key = terminal.read_key(fd, timeout=IDLE_SECONDS)
                except EOFError:
                    break
                if key is None:
                    if console.size != size:  # the window was resized
                        size = console.size
                        live.update(render.play_screen(session.view()), refresh=True)
                    continue
                if not session.press(key):
                    break
                live.update(render.play_screen(session.view()), refresh=True)
    finally:
        console.print(session.summary(), highlight=False)
