"""Farama's MiniGrid behind the environment interface: an egocentric 7 x 7 view written into an
allocentric map, absolute moves made of turns and a step forward, the carried object as the
inventory, the goal as +1 and lava as -1.

Needs the ``minigrid`` extra (``minigrid`` and ``gymnasium``); both are imported only when an
environment is opened, so the rest of ``nace`` runs without them.

How things map (``docs/minigrid.md`` has the whole table):

- Cells are glyphs: ``#`` wall, `` `` empty, ``*`` goal, ``~`` lava, ``_`` floor, ``o`` ball,
  ``x`` box, keys are the lower-case initial of their colour (``y`` a yellow key), locked doors
  the upper-case one (``Y``), a closed door ``+`` and an open one ``/``; ``@`` is the agent and
  ``?`` an object type this adapter does not know. Cells inside the view that MiniGrid hides
  (behind walls and closed doors) are ``.``: not seen. After a step, the cell behind the agent
  (the one it just left, or one it saw a moment ago) is reported too.
- The action ``right`` turns the agent to face east (0, 1 or 2 turns), then, only where it can
  matter, picks up what lies ahead (hands empty and something to pick up) or toggles the door
  ahead (a closed door, or a locked one while carrying the key of its colour), then steps
  forward, unless the cell it goes into changed while it turned (an obstacle walked in,
  ``fresh_steps``) or had not been shown this episode before the turns (``unseen_steps``):
  then the move ends with the turns, and the agent chooses again on what they showed. Every one of
  those MiniGrid actions is an environment timestep and is counted in ``timesteps``.
- Action modes (:data:`VERBS`) add actions done facing a way, ``VERB-DIRECTION``: turn to face
  it, then MiniGrid's drop (``moves+drop``), or its pick up, drop or toggle (``explicit``,
  where a move only turns and steps forward and the adapter decides nothing). ``auto``, the
  default, offers drop only where a layout holds more than one object that can be carried.
  Any mode ending in ``+stay`` adds ``stay``: a quarter turn where the agent stands.
- The view is worked out from the grid when it is needed (:func:`view_of`), the same view as
  MiniGrid's observation image, which is then not made after every action.
- The values are ``(score, carrying)``: +1 when MiniGrid pays a reward, -1 for stepping into
  lava; ``carrying`` is 0 for nothing, else ``1 + CARRIED.index(glyph)`` of the object held.
"""

from __future__ import annotations

import contextlib
import difflib
import sys
import warnings
from typing import Any, Iterator, Optional

import numpy as np

from nace_cli.errors import MissingExtraError, TargetError
from nace_cli.world.env import EnvSpec, Observation

ACTIONS = ("left", "right", "up", "down")
"""The four absolute moves every action mode has."""
VERBS = {"moves": (), "moves+drop": ("drop",), "explicit": ("pickup", "drop", "toggle")}
"""The action modes, by the verbs each adds to the moves: ``VERB-left`` turns to face left
and then does that MiniGrid action. In ``moves`` and ``moves+drop`` a move picks up and
toggles where that can matter (the adapter decides); in ``explicit`` a move only moves."""
STAY = "stay"
"""The action that moves nothing: a quarter turn clockwise where the agent stands, one
MiniGrid timestep. A mode ending in ``+stay`` adds it to its actions."""
ACTION_MODES = ("auto", *VERBS, *(f"{mode}+{STAY}" for mode in ("auto", *VERBS)))
"""``auto`` is ``moves+drop`` where the first layout holds more than one object that can be
carried (putting one down can then matter), else ``moves``."""
HEADING = {"right": 0, "down": 1, "left": 2, "up": 3}
"""MiniGrid's direction numbers: 0 faces east (+x), 1 south (+y), 2 west, 3 north."""
STEP = ((0, 1), (1, 0), (0, -1), (-1, 0))
"""``(drow, dcol)`` of a step forward, by direction number."""
ARROWS = ">v<^"

# MiniGrid's own numbering of actions, object types, colours and door states
TURN_LEFT, TURN_RIGHT, FORWARD, PICKUP, DROP, TOGGLE = 0, 1, 2, 3, 4, 5
VERB_ACTION = {"pickup": PICKUP, "drop": DROP, "toggle": TOGGLE}
UNSEEN, EMPTY, WALL, FLOOR, DOOR, KEY, BALL, BOX, GOAL, LAVA, AGENT = range(11)
COLOURS = ("red", "green", "blue", "purple", "yellow", "grey")
COLOUR_LETTERS = "rgbpye"
"""One letter per colour, in MiniGrid's colour order (grey is ``e``)."""
OPEN, CLOSED, LOCKED = 0, 1, 2

AGENT_GLYPH = "@"
HIDDEN = "."
UNKNOWN_TYPE = "?"
PLAIN = {EMPTY: " ", WALL: "#", FLOOR: "_", BALL: "o", BOX: "x", GOAL: "*", LAVA: "~",
         AGENT: AGENT_GLYPH}
"""Glyphs of the object types whose colour does not change what they do."""
CARRIED = COLOUR_LETTERS + "ox" + UNKNOWN_TYPE
"""What can be carried, by glyph: the keys of every colour, a ball, a box, and (last) an object
this adapter does not know."""


def glyph_of(kind: int, colour: int, state: int) -> str:
    """The glyph of one encoded MiniGrid cell ``(type, colour, state)``."""
    if kind == UNSEEN:
        return HIDDEN
    if kind == KEY:
        return COLOUR_LETTERS[colour] if 0 <= colour < len(COLOUR_LETTERS) else UNKNOWN_TYPE
    if kind == DOOR:
        if state == OPEN:
            return "/"
        if state == CLOSED:
            return "+"
        if state == LOCKED and 0 <= colour < len(COLOUR_LETTERS):
            return COLOUR_LETTERS[colour].upper()
        return UNKNOWN_TYPE
    return PLAIN.get(kind, UNKNOWN_TYPE)


_GLYPHS: dict[tuple[int, int, int], str] = {}


def _glyph_known(kind: int, colour: int, state: int) -> str:
    """:func:`glyph_of`, each encoding worked out once."""
    glyph = _GLYPHS.get((kind, colour, state))
    if glyph is None:
        glyph = _GLYPHS[(kind, colour, state)] = glyph_of(kind, colour, state)
    return glyph


def colour_name(colour: int) -> str:
    return COLOURS[colour] if 0 <= colour < len(COLOURS) else "unknown-coloured"


def legend() -> tuple[tuple[str, str], ...]:
    """``(glyph, name)`` for every glyph this adapter draws, for people reading rules."""
    names = [(" ", "empty"), ("#", "wall"), ("*", "goal"), ("~", "lava"), ("_", "floor"),
             ("o", "ball"), ("x", "box"), ("+", "closed door"), ("/", "open door"),
             (AGENT_GLYPH, "agent"), (UNKNOWN_TYPE, "unknown object")]
    for letter, colour in zip(COLOUR_LETTERS, COLOURS):
        names.append((letter, f"{colour} key"))
        names.append((letter.upper(), f"locked {colour} door"))
    return tuple(names)


def carried_name(code: int) -> str:
    """What a ``carrying`` value means, for people."""
    if code == 0:
        return "nothing"
    if not 1 <= code <= len(CARRIED):
        return dict(legend())[UNKNOWN_TYPE]
    return dict(legend()).get(CARRIED[code - 1], "something")


def carried_code(held: Optional[tuple[int, int, int]]) -> int:
    """The ``carrying`` value of an encoded carried object (None: empty hands, 0)."""
    if held is None:
        return 0
    glyph = glyph_of(*held)
    return CARRIED.index(glyph if glyph in CARRIED else UNKNOWN_TYPE) + 1


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Around MiniGrid's and gymnasium's own code: what they print (BabyAI's "Sampling
    rejected") goes to stderr, so that stdout stays the command's (``--json``), and their
    deprecation warnings are not shown."""
    with contextlib.redirect_stdout(sys.stderr), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        warnings.filterwarnings("ignore", module=r"(gymnasium|minigrid)(\.|$)")
        warnings.filterwarnings("ignore", message=r".*(gymnasium|gym\b|minigrid)")
        yield


def _modules():
    try:
        with quiet():
            import gymnasium
            import minigrid  # noqa: F401  (importing it registers the environments)
            from minigrid.minigrid_env import MiniGridEnv
    except ImportError:
        raise MissingExtraError("a minigrid: target", "minigrid") from None
    return gymnasium, MiniGridEnv


def _wall() -> Any:
    from minigrid.core.world_object import Wall
    return Wall()


_PLACES: dict[tuple[int, int], tuple[tuple[int, int], ...]] = {}


def view_places(size: int, heading: int) -> tuple[tuple[int, int], ...]:
    """Where each place of a ``size`` x ``size`` egocentric view lies on the map, as
    ``(drow, dcol)`` from the agent facing ``heading``, indexed ``[i * size + j]``: ``i``
    across the view left to right as the agent faces, ``j`` from the far row (0) to the
    agent's own (``size - 1``), whose middle place is the agent's."""
    places = _PLACES.get((size, heading))
    if places is None:
        forward_row, forward_col = STEP[heading]
        right_row, right_col = forward_col, -forward_row  # a quarter turn clockwise
        places = _PLACES[(size, heading)] = tuple(
            (forward_row * (size - 1 - j) + right_row * (i - size // 2),
             forward_col * (size - 1 - j) + right_col * (i - size // 2))
            for i in range(size) for j in range(size))
    return places


def view_of(core: Any, outside: Any) -> list[tuple[int, int, int]]:
    """What MiniGrid's own observation image holds, worked out from the grid directly: the
    encoded cell ``(type, colour, state)`` of every place of the egocentric view, indexed as
    :func:`view_places`, ``(0, 0, 0)`` where the view is hidden.

    It is the same view as ``core.gen_obs()["image"]`` (a test compares the two after every
    action of many episodes) at a fraction of the cost: MiniGrid copies the view out of the
    grid into a new grid and rotates that one up to four times, object by object. ``outside``
    stands for a place beyond the grid's edge, which MiniGrid sees as a wall."""
    size = int(core.agent_view_size)
    col, row = int(core.agent_pos[0]), int(core.agent_pos[1])
    grid = core.grid
    width, height, things = grid.width, grid.height, grid.grid  # things[y * width + x]
    objects = [things[(row + drow) * width + col + dcol]
               if 0 <= row + drow < height and 0 <= col + dcol < width else outside
               for drow, dcol in view_places(size, int(core.agent_dir))]
    own = (size // 2) * size + size - 1  # the agent's place
    if core.see_through_walls:
        seen = [True] * (size * size)
    else:
        # sight spreads row by row away from the agent, first rightwards and then leftwards
        # along the row, from each seen place that does not block it to its neighbour along
        # the row and to the two places ahead of the pair
        seen = [False] * (size * size)
        seen[own] = True
        sweeps = [(i, size) for i in range(size - 1)] + \
            [(i, -size) for i in range(size - 1, 0, -1)]
        for j in range(size - 1, -1, -1):
            for i, step in sweeps:
                place = i * size + j
                thing = objects[place]
                if not seen[place] or (thing is not None and not thing.see_behind()):
                    continue
                seen[place + step] = True
                if j > 0:
                    seen[place + step - 1] = True
                    seen[place - 1] = True
    held = core.carrying
    objects[own] = held if held else None  # the agent sees what it carries in its own place
    empty, hidden = (EMPTY, 0, 0), (UNSEEN, 0, 0)
    return [(empty if thing is None else thing.encode()) if visible else hidden
            for thing, visible in zip(objects, seen)]


def environment_ids() -> list[str]:
    """The registered MiniGrid environment ids."""
    gymnasium, _ = _modules()
    return sorted(env_id for env_id, entry in gymnasium.registry.items()
                  if str(entry.entry_point).startswith("minigrid."))


class MiniGridWorld:
    """One MiniGrid environment, as the NACE agent sees it."""

    def __init__(self, env_id: str, slippery: Optional[float] = None,
                 actions: Optional[str] = None, fresh_steps: bool = True,
                 unseen_steps: bool = True) -> None:
        gymnasium, minigrid_env = _modules()
        known = environment_ids()
        if env_id not in known:
            near = difflib.get_close_matches(env_id, known, n=3)
            hint = f"; did you mean {', '.join(near)}?" if near else \
                " (ids look like MiniGrid-Empty-8x8-v0)"
            raise TargetError(f"no MiniGrid environment '{env_id}'{hint}")
        try:
            with quiet():
                self.env = gymnasium.make(env_id, disable_env_checker=True)
        except Exception as error:  # a registered id whose constructor fails (missing arguments)
            raise TargetError(f"cannot make MiniGrid environment '{env_id}': {error}") from None
        self.core = self.env.unwrapped  # wrappers no longer pass attributes through
        if not isinstance(self.core, minigrid_env):
            raise TargetError(f"'{env_id}' is not a MiniGrid grid world")
        kind = type(self.core)
        self.own_view = kind.gen_obs is minigrid_env.gen_obs and \
            kind.gen_obs_grid is minigrid_env.gen_obs_grid
        """Whether the agent's view is worked out here (:func:`view_of`) when it is needed, not
        by MiniGrid after every one of its actions (most are turns whose view nobody reads):
        wherever the environment keeps MiniGrid's own way of making it. Its observations are
        then left empty."""
        if self.own_view:
            core = self.core
            self.core.gen_obs = lambda: {"image": None, "direction": core.agent_dir,
                                         "mission": core.mission}
        self._outside = _wall()
        self.env_id = env_id
        self.slippery = float(slippery or 0.0)
        self.rng = np.random.default_rng(0)
        self.offered = int(getattr(self.env.action_space, "n", TOGGLE + 1))
        """How many of MiniGrid's actions the environment takes: some take only the turns and
        forward (Dynamic-Obstacles), and MiniGrid does any other as a left turn."""
        mode = actions or "auto"
        self.stays = mode.endswith("+" + STAY) and mode in ACTION_MODES
        """Whether the agent has :data:`STAY` beside its moves."""
        self.action_mode = self._chosen_mode(mode[:-len(STAY) - 1] if self.stays else mode)
        """The action mode in use: one of :data:`VERBS` (``auto`` resolved)."""
        self.implicit = self.action_mode != "explicit"
        """Whether a move picks up and toggles where that can matter."""
        self.fresh_steps = fresh_steps
        """Whether a move that turns first ends with the turns where the cell it goes into
        changed while the agent turned (an obstacle walked into it): the step forward was
        chosen on what the agent saw before the turns, and is not made on what it has not
        seen. Where nothing moves by itself this never happens."""
        self.unseen_steps = unseen_steps
        """Whether a move that turns first ends with the turns where the cell it goes into
        had not been shown this episode before the turns: the agent chose it not knowing what
        is there, and sees it now."""
        self._shown: set[tuple[int, int]] = set()
        """The map cells shown to the agent since the episode began."""
        self.actions = ACTIONS + tuple(f"{verb}-{move}" for verb in VERBS[self.action_mode]
                                       for move in ACTIONS) + ((STAY,) if self.stays else ())
        self.spec = EnvSpec(
            name=env_id, actions=self.actions, value_names=("score", "carrying"),
            map_shape=(int(self.core.height), int(self.core.width)),
            view=(int(self.core.agent_view_size) - 1,) * 2,
            symmetric=True, action_independent=True, objective=None, glyph_names=legend(),
            value_labels=tuple(("carrying", code, carried_name(code))
                               for code in range(len(CARRIED) + 1)))
        self.score = 0
        self.steps = 0
        """MiniGrid timesteps in this episode."""
        self.done = True
        self._image: Any = None
        """MiniGrid's last observation image, where the view is not :attr:`own_view`."""
        self._view: Optional[list[tuple[int, int, int]]] = None
        """The present view, encoded as :func:`view_of` gives it; None until it is needed."""

    def mode_name(self) -> str:
        """The action mode in use, ``auto`` resolved, as ``--actions`` would name it."""
        return self.action_mode + (f"+{STAY}" if self.stays else "")

    def _chosen_mode(self, mode: str) -> str:
        if mode not in ACTION_MODES:
            raise TargetError(f"no action mode '{mode}' (modes: {', '.join(ACTION_MODES)})")
        missing = [verb for verb in VERBS.get(mode, ()) if VERB_ACTION[verb] >= self.offered]
        if missing:
            raise TargetError(f"action mode '{mode}' needs {', '.join(missing)}, which "
                              f"'{self.env_id}' does not take (its actions are the turns "
                              f"and forward); use --actions moves")
        if mode != "auto":
            return mode
        if VERB_ACTION["drop"] >= self.offered:
            return "moves"
        with quiet():  # a look at one layout; every episode reseeds or goes on from reset
            self.env.reset(seed=0)
        carriable = sum(1 for thing in self.core.grid.grid
                        if thing is not None and thing.can_pickup())
        return "moves+drop" if carriable > 1 else "moves"

    # --- the environment interface ---
    def reset(self, seed: Optional[int] = None) -> Observation:
        """A new episode; a seed restarts MiniGrid's generator (and the slip generator)."""
        with quiet():
            if seed is not None:
                self.rng = np.random.default_rng([seed, 2])
                observed, _ = self.env.reset(seed=int(seed))
            else:
                observed, _ = self.env.reset()
        self._image, self._view = observed["image"], None
        self.score = 0
        self.steps = 0
        self.done = False
        self._shown = set()
        return self._observe(False, 0, 0.0, (), 0)

    def step(self, action: str) -> Observation:
        if self.done:
            raise RuntimeError("the episode has ended; call reset() first")
        if action not in self.actions:
            raise ValueError(f"action {action!r} is not one of {self.actions}")
        with quiet():
            return self._step(action)

    def _step(self, action: str) -> Observation:
        if self.slippery and self.rng.random() < self.slippery:
            action = self.actions[int(self.rng.integers(len(self.actions)))]
        verb, _, move = action.rpartition("-")
        core = self.core
        payoff, timesteps, events = 0.0, 0, []
        terminated = truncated = False

        def act(minigrid_action: int) -> None:
            nonlocal payoff, timesteps, terminated, truncated
            observed, reward, terminated, truncated, _ = self.env.step(minigrid_action)
            self._image, self._view = observed["image"], None
            payoff += float(reward)
            timesteps += 1

        if move == STAY:
            turns, into, unseen = [TURN_RIGHT], None, False
        else:
            quarter_turns = (HEADING[move] - int(core.agent_dir)) % 4  # clockwise
            turns = [TURN_LEFT] if quarter_turns == 3 else [TURN_RIGHT] * quarter_turns
            into = self._cell_toward(move) if turns and self.fresh_steps and not verb else None
            unseen = bool(turns) and self.unseen_steps and not verb and \
                self._toward(move) not in self._shown
        for turn in turns:
            act(turn)
            if terminated or truncated:
                break
        stale = move == STAY  # the turn was all of it
        if into is not None and self._cell_toward(move) != into:
            stale = True
            events.append("the way changed while turning")
        elif unseen:
            stale = True
            events.append("turned to see the way")
        if verb and not (terminated or truncated):
            held, before = self._held(), self._ahead()
            act(VERB_ACTION[verb])
            after = self._ahead()
            if held is None and self._held() is not None:
                events.append(f"picked up {carried_name(self._carrying())}")
            elif held is not None and self._held() is None:
                events.append(f"put down {carried_name(carried_code(held))}")
            elif after[0] == DOOR and after[2] != before[2]:
                events.append(f"{'opened' if after[2] == OPEN else 'closed'} the "
                              f"{colour_name(after[1])} door")
        elif self.implicit and not (terminated or truncated or stale):
            ahead = self._ahead()
            held = self._held()
            if ahead[0] in (KEY, BALL, BOX) and held is None and PICKUP < self.offered:
                act(PICKUP)
                if core.carrying is not None:
                    events.append(f"picked up {carried_name(self._carrying())}")
            elif ahead[0] == DOOR and TOGGLE < self.offered and (ahead[2] == CLOSED or (
                    ahead[2] == LOCKED and held is not None
                    and held[:2] == (KEY, ahead[1]))):  # only the key of the door's colour
                act(TOGGLE)
                if self._ahead()[2] == OPEN:
                    events.append(f"opened the {colour_name(ahead[1])} door")
        if not verb and not (terminated or truncated or stale):
            act(FORWARD)
        reward = 0
        if payoff > 0:
            reward = 1
            events.append("goal reached")
        elif terminated and self._under_agent() == LAVA:
            reward = -1
            events.append("fell into lava")
        elif payoff < 0:
            reward = -1
            events.append("penalised")
        if truncated and not terminated:
            events.append("time out")
        self.score += reward
        self.steps += timesteps
        self.done = bool(terminated or truncated)
        return self._observe(True, reward, payoff, tuple(events), timesteps,
                             timed_out=truncated and not terminated,
                             unfinished=stale and move != STAY)

    def look(self) -> Observation:
        """What the agent sees of MiniGrid's present state, without acting (for a state that
        was set from outside, as tests do)."""
        self._image = None if self.own_view else self.core.gen_obs()["image"]
        self._view = None
        return self._observe(False, 0, 0.0, (), 0)

    # --- inside ---
    def agent_cell(self) -> tuple[int, int]:
        """The agent's map cell ``(row, col)``, as plain ints."""
        x, y = self.core.agent_pos
        return int(y), int(x)

    def _toward(self, move: str) -> tuple[int, int]:
        """The map cell ``(row, col)`` next to the agent the way ``move`` goes."""
        row, col = self.agent_cell()
        drow, dcol = STEP[HEADING[move]]
        return row + drow, col + dcol

    def _cell_toward(self, move: str) -> tuple[int, ...]:
        """What the grid holds in the cell next to the agent the way ``move`` goes, encoded
        (empty: nothing, or outside the grid)."""
        row, col = self._toward(move)
        if not (0 <= col < self.core.width and 0 <= row < self.core.height):
            return ()
        cell = self.core.grid.get(col, row)
        return () if cell is None else tuple(int(v) for v in cell.encode())

    def _held(self) -> Optional[tuple[int, int, int]]:
        """The carried object, encoded ``(type, colour, state)``; None for empty hands."""
        held = self.core.carrying
        return None if held is None else tuple(int(v) for v in held.encode())

    def _carrying(self) -> int:
        return carried_code(self._held())

    def _encoded(self) -> list[tuple[int, int, int]]:
        """The present view, encoded (:func:`view_of`)."""
        if self._view is None:
            if self.own_view:
                self._view = view_of(self.core, self._outside)
            else:
                size = self._image.shape[0]
                self._view = [(kind, colour, state) for kind, colour, state, *_ in
                              self._image.reshape(size * size, -1).tolist()]
        return self._view

    def _ahead(self) -> tuple[int, int, int]:
        """The encoded cell right in front of the agent, as its own view shows it."""
        size = int(self.core.agent_view_size)
        return self._encoded()[(size // 2) * size + size - 2]

    def _under_agent(self) -> int:
        x, y = self.core.agent_pos
        cell = self.core.grid.get(int(x), int(y))
        return EMPTY if cell is None else int(cell.encode()[0])

    def view_cells(self) -> dict[tuple[int, int], str]:
        """What the agent sees now: map cell ``(row, col)`` to glyph, for every cell of the
        egocentric view inside the grid and not hidden; the agent's own cell is ``@``."""
        row, col = self.agent_cell()
        height, width = self.spec.map_shape
        cells = {}
        for (drow, dcol), encoded in zip(view_places(int(self.core.agent_view_size),
                                                     int(self.core.agent_dir)),
                                         self._encoded()):
            r, c = row + drow, col + dcol
            if 0 <= r < height and 0 <= c < width:
                glyph = _glyph_known(*encoded)
                if glyph != HIDDEN:
                    cells[(r, c)] = glyph
        cells[(row, col)] = AGENT_GLYPH
        return cells

    def _observe(self, stepped: bool, reward: int, payoff: float, events: tuple[str, ...],
                 timesteps: int, timed_out: bool = False,
                 unfinished: bool = False) -> Observation:
        cells = self.view_cells()
        agent = self.agent_cell()
        if stepped:
            # the view never shows the cell behind the agent, which after a step is the one it
            # just left, or, when it did not move, one it saw a moment ago: it is reported, or
            # the agent's map would keep a copy of the agent where it stood, and a turn about
            # would step into a cell it could not compare with the step before
            forward = STEP[int(self.core.agent_dir)]
            behind = (agent[0] - forward[0], agent[1] - forward[1])
            height, width = self.spec.map_shape
            if 0 <= behind[0] < height and 0 <= behind[1] < width:
                cell = self.core.grid.get(behind[1], behind[0])
                cells[behind] = " " if cell is None else \
                    glyph_of(*(int(v) for v in cell.encode()))
        self._shown.update(cells)
        rows = [r for r, _ in cells]
        cols = [c for _, c in cells]
        top, left = min(rows), min(cols)
        grid = [[HIDDEN] * (max(cols) - left + 1) for _ in range(max(rows) - top + 1)]
        for (r, c), glyph in cells.items():
            grid[r - top][c - left] = glyph
        return Observation(window=tuple("".join(line) for line in grid), origin=(top, left),
                           agent=agent, values=(self.score, self._carrying()), reward=reward,
                           episode_end=self.done, events=events, timesteps=timesteps,
                           payoff=payoff, timed_out=bool(timed_out),
                           unfinished=bool(unfinished))

    def full_grid(self) -> list[str]:
        """The whole grid as glyph rows, without the agent: the truth, for tests and people."""
        encoded = self.core.grid.encode()  # indexed [x, y]
        return ["".join(glyph_of(*(int(v) for v in encoded[x, y]))
                        for x in range(encoded.shape[0]))
                for y in range(encoded.shape[1])]

    def render_rows(self) -> list[str]:
        """The whole grid, the agent drawn as an arrow the way it faces: for people watching,
        never for the agent."""
        rows = [list(line) for line in self.full_grid()]
        r, c = self.agent_cell()
        rows[r][c] = ARROWS[int(self.core.agent_dir)]
        return ["".join(line) for line in rows]
