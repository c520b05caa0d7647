"""The grid simulator: plays a level and shows it only through the agent's view window.

One step runs in a fixed, documented order:

1. the action (possibly replaced by a random one on a slippery level);
2. the agent's move: into free space, onto an object it consumes, or a bump that the object
   type handles itself (pushing, swapping, taking, giving);
3. the self-moving objects, each once, in reading order of where they stood before the step;
4. the outcome: score and inventory changes collected during the step are applied together,
   and the episode ends when its length is reached or a level's last object of a kind is gone.

All randomness comes from one generator seeded by ``reset(seed)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from nace_cli.world.env import EnvSpec, Observation
from nace_cli.world.level import DIRECTIONS, Level
from nace_cli.world.objects import TYPES_BY_NAME, ObjectType

Pos = tuple[int, int]
OUTSIDE = ObjectType("outside", "", "beyond the edge of the map")


@dataclass
class Outcome:
    """What one step did, collected while it runs and applied at its end."""

    score: int = 0
    items: dict[str, int] = field(default_factory=dict)
    events: list[str] = field(default_factory=list)
    objectives: int = 0
    """Times the level's objective arrangement came about, however briefly."""


class Board:
    """The mutable cells of a running level, and the operations object hooks may use."""

    def __init__(self, level: Level, rng: np.random.Generator, items: tuple[str, ...]) -> None:
        legend = dict(level.legend)
        self.cells: list[list[str]] = [[legend[g] for g in row] for row in level.rows]
        self.height, self.width = level.height, level.width
        self.agent: Pos = next((r, c) for r in range(self.height) for c in range(self.width)
                               if TYPES_BY_NAME[self.cells[r][c]].agent)
        self.rng = rng
        self.held: dict[str, int] = {item: 0 for item in items}
        self.outcome = Outcome()
        objective = level.objective
        self._objective = None if objective is None else (
            objective.first, objective.second, objective.offset)

    # --- queries ---
    def type_at(self, pos: Pos) -> ObjectType:
        r, c = pos
        if 0 <= r < self.height and 0 <= c < self.width:
            return TYPES_BY_NAME[self.cells[r][c]]
        return OUTSIDE

    def inventory(self, item: str) -> int:
        return self.held.get(item, 0) + self.outcome.items.get(item, 0)

    def count(self, type_name: str) -> int:
        return sum(row.count(type_name) for row in self.cells)

    # --- changes ---
    def put(self, pos: Pos, type_name: str) -> None:
        self.cells[pos[0]][pos[1]] = type_name
        if self._objective is not None and type_name in self._objective[:2]:
            self._count_objective(pos, type_name)

    def _count_objective(self, pos: Pos, type_name: str) -> None:
        """The object just put at ``pos`` completes the objective with its partner."""
        first, second, (dr, dc) = self._objective
        if type_name == first and self.type_at((pos[0] + dr, pos[1] + dc)).name == second:
            self.outcome.objectives += 1
        elif type_name == second and self.type_at((pos[0] - dr, pos[1] - dc)).name == first:
            self.outcome.objectives += 1

    def move_agent(self, pos: Pos) -> None:
        agent_name = self.cells[self.agent[0]][self.agent[1]]
        self.put(self.agent, "free")
        self.put(pos, agent_name)
        self.agent = pos

    def add_score(self, amount: int) -> None:
        self.outcome.score += amount

    def add_item(self, item: str, amount: int) -> None:
        self.outcome.items[item] = self.outcome.items.get(item, 0) + amount

    def record(self, event: str) -> None:
        self.outcome.events.append(event)

    def random_free_cell(self, open_neighbours: bool = False,
                         column: Optional[int] = None) -> Optional[Pos]:
        """A uniformly drawn free cell; ``open_neighbours``: inside the border with four free
        neighbours (falling back to any free cell); ``column``: only in that column."""
        free = [(r, c) for r in range(self.height) for c in range(self.width)
                if self.type_at((r, c)).free and (column is None or c == column)]
        if open_neighbours:
            roomy = [(r, c) for r, c in free if 0 < r < self.height - 1 and 0 < c < self.width - 1
                     and all(self.type_at((r + dr, c + dc)).free
                             for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)))]
            free = roomy or free
        if not free:
            return None
        return free[int(self.rng.integers(len(free)))]

    def respawn(self, type_name: str, pos: Optional[Pos]) -> None:
        if pos is None:
            self.record(f"no room for a new {type_name}")
        else:
            self.put(pos, type_name)


class GridWorld:
    """A level being played: the environment interface that agents use, and nothing more."""

    def __init__(self, level: Level, slippery: Optional[float] = None) -> None:
        self.level = level
        self.slippery = level.slippery if slippery is None else slippery
        self.carried_out: Optional[str] = None
        """The action the last step carried out: the one asked for, or the random one a slip
        put in its place. For a harness that checks what an agent made of its slips
        (``benchmarks/slip_audit.py``); no agent sees it."""
        items: dict[str, None] = {}
        for name in level.object_names():
            for item in TYPES_BY_NAME[name].items:
                items.setdefault(item, None)
        self.items = tuple(items)
        legend = dict(level.legend)
        self._glyph = {name: glyph for glyph, name in legend.items()}
        self._glyph[OUTSIDE.name] = ""
        objective = None
        if level.objective is not None:
            o = level.objective
            objective = (self._glyph[o.first], self._glyph[o.second], o.offset)
        self.spec = EnvSpec(
            name=level.name, actions=level.actions, value_names=("score",) + self.items,
            map_shape=(level.height, level.width), view=level.view,
            symmetric=level.symmetric, action_independent=level.action_independent,
            objective=objective, glyph_names=tuple((g, n) for g, n in level.legend))
        self.rng = np.random.default_rng(0)
        self.board = Board(level, self.rng, self.items)
        self.score = 0
        self.steps = 0
        self.done = False
        self._blind = False
        """A copy for a search draws no view window: nobody looks at it."""
        # Only a self-moving object makes one (a cat turning, a pong ball re-entering), so a
        # level with none at the start never needs the per-step scan for them.
        self._moves_itself = any(TYPES_BY_NAME[name].motion is not None
                                 for name in level.object_names())

    # --- the environment interface ---
    def reset(self, seed: Optional[int] = None) -> Observation:
        """Start a new episode; a seed restarts the random generator."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.board = Board(self.level, self.rng, self.items)
        self.score = 0
        self.steps = 0
        self.done = False
        return self._observe(0, ())

    def step(self, action: str) -> Observation:
        if self.done:
            raise RuntimeError("the episode has ended; call reset() first")
        if action not in self.spec.actions:
            raise ValueError(f"action {action!r} is not one of {self.spec.actions}")
        board = self.board
        board.outcome = Outcome()
        if self.slippery and self.rng.random() < self.slippery:
            action = self.spec.actions[int(self.rng.integers(len(self.spec.actions)))]
        self.carried_out = action
        self._move_agent(DIRECTIONS[action])
        movers = [] if not self._moves_itself else [
            (r, c, name) for r, row in enumerate(board.cells) for c, name in enumerate(row)
            if TYPES_BY_NAME[name].motion is not None]
        for r, c, name in movers:
            if board.cells[r][c] == name:
                TYPES_BY_NAME[name].motion(board, (r, c))
        outcome = board.outcome
        for item, amount in outcome.items.items():
            board.held[item] += amount
        self.score += outcome.score
        self.steps += 1
        level = self.level
        timed_out = level.episode_length is not None and self.steps >= level.episode_length
        if level.ends_when_gone is not None and board.count(level.ends_when_gone) == 0:
            outcome.events.append("level complete")
            timed_out = False
            self.done = True
        self.done = self.done or timed_out
        return self._observe(outcome.score, tuple(outcome.events), timed_out,
                             outcome.objectives)

    # --- inside ---
    def _move_agent(self, direction: Pos) -> None:
        if direction == (0, 0):
            return
        board = self.board
        target = (board.agent[0] + direction[0], board.agent[1] + direction[1])
        kind = board.type_at(target)
        if kind.bump is not None:
            kind.bump(board, target, direction)
            return
        if not kind.enterable:
            return
        if kind.requires is not None:
            if board.inventory(kind.requires) <= 0:
                return
            board.add_item(kind.requires, -1)
        if kind.collects is not None:
            board.add_item(kind.collects, 1)
        if kind.score:
            board.add_score(kind.score)
        if not kind.free:
            board.record(f"{kind.name} {'entered' if kind.requires else 'taken'}")
        board.move_agent(target)
        if kind.respawns == "free":
            board.respawn(kind.name, board.random_free_cell())

    def _observe(self, reward: int, events: tuple[str, ...], timed_out: bool = False,
                 objectives: int = 0) -> Observation:
        board = self.board
        (ar, ac), (side, updown) = board.agent, self.level.view
        top, left = max(0, ar - updown), max(0, ac - side)
        bottom, right = min(board.height, ar + updown + 1), min(board.width, ac + side + 1)
        window = () if self._blind else tuple(
            "".join(self._glyph[name] for name in board.cells[r][left:right])
            for r in range(top, bottom))
        values = (self.score,) + tuple(board.held[item] for item in self.items)
        return Observation(window=window, origin=(top, left), agent=board.agent,
                           values=values, reward=reward, episode_end=self.done, events=events,
                           timed_out=timed_out, objectives=objectives)

    # --- for searches over the world's own states (the all-knowing reference) ---
    def copy(self, rng: np.random.Generator) -> "GridWorld":
        """A copy of the running level whose future is its own: the same cells, values and
        time, random draws from ``rng``, no slipping, and observations without a view
        window. The agent never sees one."""
        twin = object.__new__(GridWorld)
        twin.__dict__.update(self.__dict__)
        twin.slippery = 0.0
        twin.rng = rng
        twin._blind = True
        board = object.__new__(Board)
        board.__dict__.update(self.board.__dict__)
        board.cells = [row[:] for row in self.board.cells]
        board.held = dict(self.board.held)
        board.rng = rng
        board.outcome = Outcome()
        twin.board = board
        return twin

    def state_key(self) -> tuple:
        """What tells two states of the running level apart: cells and held items."""
        board = self.board
        return tuple(map(tuple, board.cells)), tuple(board.held.values())

    def render_rows(self) -> list[str]:
        """The whole map as glyph rows: for people watching, never for the agent."""
        return ["".join(self._glyph[name] for name in row) for row in self.board.cells]
