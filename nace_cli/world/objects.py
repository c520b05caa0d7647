"""The object types of the grid world: one table of their properties and small behaviour hooks.

Every behaviour of the simulator is declared here, per object type. The step function in
``simulator.py`` never asks which type a cell holds; it asks the type what happens.

Hooks receive the board (``simulator.Board``), the position of the object and, for bumps, the
direction the agent moved in. Positions are ``(row, col)``; directions are ``(drow, dcol)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Optional

if TYPE_CHECKING:  # pragma: no cover
    from nace_cli.world.simulator import Board

Pos = tuple[int, int]
BumpHook = Callable[["Board", Pos, Pos], None]
MotionHook = Callable[["Board", Pos], None]


@dataclass(frozen=True)
class ObjectType:
    """What one kind of cell is and does.

    The plain fields cover the common case of the agent walking onto an object and consuming
    it; ``bump`` replaces that for objects with their own interaction, and ``motion`` makes an
    object move by itself once per step, after the agent.
    """

    name: str
    glyph: str
    summary: str
    enterable: bool = False
    """The agent may move onto the cell; whatever was there is consumed."""
    score: int = 0
    """Score change when the agent enters the cell."""
    collects: Optional[str] = None
    """Inventory item gained when the agent enters the cell."""
    requires: Optional[str] = None
    """Inventory item needed, and used up, to enter the cell."""
    respawns: Optional[str] = None
    """After being consumed, a new one appears on a random cell of this kind ("free")."""
    bump: Optional[BumpHook] = None
    """Interaction when the agent moves into the cell, instead of entering it."""
    motion: Optional[MotionHook] = None
    """Self-motion, applied once per step after the agent's move."""
    items: tuple[str, ...] = ()
    """Inventory items this object can change; they become part of the values vector."""
    free: bool = False
    """Empty floor: where respawned and pushed objects may go."""
    agent: bool = False


# --- bump hooks: the agent moves into the object at ``pos`` going in ``direction`` ----------


def _ahead(pos: Pos, direction: Pos) -> Pos:
    return (pos[0] + direction[0], pos[1] + direction[1])


def swap_with_agent(board: "Board", pos: Pos, direction: Pos) -> None:
    """Cup: the agent and the cup trade places; a cup right above a table is put away."""
    old_agent = board.agent
    board.move_agent(pos)
    board.put(old_agent, "cup")
    below = (old_agent[0] + 1, old_agent[1])
    if board.type_at(below).name == "table":
        board.record("cup on table")
        elsewhere = board.random_free_cell()  # drawn while the cup still stands there
        board.put(old_agent, "free")
        board.respawn("cup", elsewhere)


def push_ball(board: "Board", pos: Pos, direction: Pos) -> None:
    """Soccer ball: rolls on into free space, breaks a fence, scores in a goal."""
    beyond = _ahead(pos, direction)
    kind = board.type_at(beyond).name
    if board.type_at(beyond).free:
        board.put(beyond, "ball")
        board.move_agent(pos)
    elif kind == "fence":
        board.put(beyond, "free")
        board.record("ball broke a fence")
    elif kind == "goal":
        board.move_agent(pos)
        board.add_score(1)
        board.record("goal")
        board.respawn("ball", board.random_free_cell(open_neighbours=True))


def push_box(board: "Board", pos: Pos, direction: Pos) -> None:
    """Sokoban box: slides into free space; onto a target it is placed for good (+1)."""
    beyond = _ahead(pos, direction)
    if board.type_at(beyond).free:
        board.put(beyond, "box")
        board.move_agent(pos)
    elif board.type_at(beyond).name == "target":
        board.put(beyond, "placed box")
        board.move_agent(pos)
        board.add_score(1)
        board.record("box placed")


def take_egg(board: "Board", pos: Pos, direction: Pos) -> None:
    """Egg: taken into the inventory when the agent holds none; an empty nest stays."""
    if board.inventory("egg") == 0:
        board.add_item("egg", 1)
        board.put(pos, "nest")
        board.record("egg taken")


def return_egg(board: "Board", pos: Pos, direction: Pos) -> None:
    """Empty nest: an egg the agent holds is put back."""
    if board.inventory("egg") > 0:
        board.add_item("egg", -1)
        board.put(pos, "egg")
        board.record("egg put back")


def receive_egg(board: "Board", pos: Pos, direction: Pos) -> None:
    """Chicken: takes an egg the agent holds, for a point."""
    if board.inventory("egg") > 0:
        board.add_item("egg", -1)
        board.add_score(1)
        board.record("egg delivered")


# --- motion hooks ------------------------------------------------------------------------------


def roll_left(board: "Board", pos: Pos) -> None:
    """Pong ball: rolls left; caught by an agent right left of it, lost at the wall."""
    left = (pos[0], pos[1] - 1)
    left_type = board.type_at(left)
    if left_type.agent:
        board.add_score(1)
        board.record("catch")
    elif left_type.free:
        board.put(left, "pong ball")
        board.put(pos, "free")
        return
    else:
        board.record("ball missed")
    board.put(pos, "free")
    board.respawn("pong ball", board.random_free_cell(column=board.width - 1))


def _walk_vertically(step: int, turned: str, name: str) -> MotionHook:
    def walk(board: "Board", pos: Pos) -> None:
        ahead = (pos[0] + step, pos[1])
        if board.type_at(ahead).free:
            board.put(ahead, name)
            board.put(pos, "free")
        else:
            board.put(pos, turned)
    walk.__doc__ = f"Cat: walks {'down' if step > 0 else 'up'}; turns round when blocked."
    return walk


OBJECT_TYPES: tuple[ObjectType, ...] = (
    ObjectType("free", " ", "empty floor", enterable=True, free=True),
    ObjectType("agent", "x", "the agent", agent=True),
    ObjectType("wall", "o", "blocks the way"),
    ObjectType("food", "f", "eaten for +1; a new one appears on a random free cell",
               enterable=True, score=1, respawns="free"),
    ObjectType("battery", "b", "collected for +1", enterable=True, score=1),
    ObjectType("key", "k", "picked up into the inventory", enterable=True, collects="key",
               items=("key",)),
    ObjectType("door", "D", "opens with a key, which is used up", enterable=True,
               requires="key", items=("key",)),
    ObjectType("fence", "z", "electric: stepping on it costs 1 and destroys it",
               enterable=True, score=-1),
    ObjectType("trash", "t", "trodden away", enterable=True),
    ObjectType("cup", "u", "swaps places with the agent; put away when right above a table",
               bump=swap_with_agent),
    ObjectType("table", "T", "a table to put the cup on"),
    ObjectType("egg", "O", "taken when holding no egg; leaves an empty nest", bump=take_egg,
               items=("egg",)),
    ObjectType("nest", "_", "an empty nest: takes back a held egg", bump=return_egg,
               items=("egg",)),
    ObjectType("chicken", "4", "takes a held egg for +1", bump=receive_egg, items=("egg",)),
    ObjectType("ball", "0", "pushed; breaks fences; scores in a goal, then a new ball appears",
               bump=push_ball),
    ObjectType("goal", "H", "a soccer goal"),
    ObjectType("pong ball", "c", "rolls left; caught for +1, then re-enters on the right",
               motion=roll_left),
    ObjectType("cat", "v", "walks down, turns round when blocked",
               motion=_walk_vertically(+1, "cat up", "cat")),
    ObjectType("cat up", "^", "walks up, turns round when blocked",
               motion=_walk_vertically(-1, "cat", "cat up")),
    ObjectType("box", "#", "pushed; placed for +1 when pushed onto a target", bump=push_box),
    ObjectType("target", "=", "where a box belongs"),
    ObjectType("placed box", "*", "a box on its target, there for good"),
)

TYPES_BY_NAME: dict[str, ObjectType] = {kind.name: kind for kind in OBJECT_TYPES}
DEFAULT_LEGEND: dict[str, str] = {kind.glyph: kind.name for kind in OBJECT_TYPES}
