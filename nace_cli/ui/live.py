"""The live view of a run, and the keys of ``nace step``: the loop that decides when to draw,
reads keys, and turns them into agent steps, actions taken for the agent, and looks into what
it expects. Snapshots are made here; ``run_view.py`` draws them.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

from rich.console import Console
from rich.live import Live

from nace_cli.ui import terminal
from nace_cli.agent.agent import Decision
from nace_cli.agent.hypothesizer import Knowledge
from nace_cli.agent.predictor import Prediction
from nace_cli.agent.rules import Rule
from nace_cli.ui.run_view import RuleLine, RunSnapshot, keys_screen, live_frame, rules_page
from nace_cli.runner import AgentRun

MOVE_KEYS: dict[str, str] = {
    "up": "up", "w": "up", "down": "down", "s": "down",
    "left": "left", "a": "left", "right": "right", "d": "right", ".": "stay",
}
"""Key name (see ``terminal.read_key``) -> the action taken for the agent."""
STEP_KEYS = frozenset({"space", "enter"})
QUIT_KEYS = frozenset({"q", "ctrl-c", "ctrl-d"})
NEXT_PAGE_KEYS = frozenset({"space", "enter", "down", "page-down", "j", "n", "right"})
PREVIOUS_PAGE_KEYS = frozenset({"up", "page-up", "k", "b", "left", "backspace"})
BACK_KEYS = frozenset({"r", "q", "escape"})
FRAME_SECONDS = 1 / 30
"""Running without a delay, a frame is drawn at most this often: the agent does not wait
for the screen."""
IDLE_SECONDS = 0.25
"""How often a paused view looks up from waiting for a key, to redraw after a resize."""
MARK_ORDER = ("new", "contradicted", "confirmed", "")
"""The rules panel lists what the last step made first, then what it contradicted, then what
it confirmed, then the rest, each group most certain first."""
RULES_SHOWN = 60
"""Rules put into a snapshot for the rules panel; a terminal shows fewer."""

MAIN_BINDINGS = (("space", "step"), ("w a s d / arrows", "act"), ("i+dir", "imagine"),
                 ("p", "plan"), ("r", "rules"), ("c", "run"), ("k", "save"), ("?", "keys"),
                 ("q", "quit"))
RUNNING_BINDINGS = (("any key", "pause"), ("q", "quit"))
PAGE_BINDINGS = (("space ↓", "next page"), ("↑", "previous page"), ("r q esc", "back"))
KEY_LIST = (
    ("space, enter", "the agent takes one step of its own"),
    ("w a s d, arrows", "the agent takes that action instead, and learns from it as from "
                        "its own (. waits, where the level allows)"),
    ("i, then a direction", "imagine: the state the agent predicts for that action, "
                            "without acting"),
    ("p", "walk through the current plan's predicted states one at a time"),
    ("r", "the full list of rules, a page at a time"),
    ("c", "run continuously until any key"),
    ("k", "save the knowledge now (it is also saved on quit)"),
    ("esc", "back to the end of the plan"),
    ("?", "this list"),
    ("q, Ctrl-C", "quit"),
)


@dataclass
class ViewState:
    """What the person has asked to see, apart from the run itself."""

    screen: str = "main"
    """'main', 'rules' (the paged list) or 'keys' (the list of keys)."""
    running: bool = False
    imagined: Optional[str] = None
    """The action whose predicted outcome the third map shows."""
    plan_step: Optional[int] = None
    """The step of the plan whose predicted state the third map shows."""
    awaiting_direction: bool = False
    page: int = 0
    message: str = ""


@dataclass
class RuleLines:
    """Rules as the rules panel lists them; the notation of each rule is made once."""

    texts: dict[Rule, str] = field(default_factory=dict)

    def lines(self, knowledge: Knowledge, most: Optional[int] = None) -> tuple[RuleLine, ...]:
        learned = knowledge.last_step
        made = set(learned.made)

        def mark(rule: Rule) -> str:
            if rule in made:
                return "new"
            if rule in learned.contradicted:
                return "contradicted"
            return "confirmed" if rule in learned.confirmed else ""

        keyed = [((MARK_ORDER.index(mark(rule)), -evidence.expectation, -evidence.total, index),
                  rule) for index, (rule, evidence) in enumerate(knowledge.rules.items())]
        chosen = heapq.nsmallest(most, keyed) if most is not None else sorted(keyed)
        result = []
        for (rank, *_), rule in chosen:
            text = self.texts.get(rule)
            if text is None:
                text = self.texts[rule] = rule.notation()
            evidence = knowledge.rules[rule]
            result.append(RuleLine(text, evidence.frequency, evidence.confidence,
                                   MARK_ORDER[rank]))
        return tuple(result)


class Watch:
    """Shows a run live and, given a keyboard, lets a person drive it.

    ``steps`` ends the run after that many steps (None: when the person quits); ``keys`` is
    the file descriptor of a terminal in key-at-a-time mode, or None to only watch.
    """

    def __init__(self, run: AgentRun, console: Console, *, delay: float = 0.0,
                 keys: Optional[int] = None, steps: Optional[int] = None,
                 paused: bool = False, save: Optional[Callable[[], str]] = None,
                 keep_last_frame: bool = False) -> None:
        self.run, self.console, self.delay = run, console, delay
        self.keys, self.steps, self.save = keys, steps, save
        self.state = ViewState(running=not paused)
        self.rule_lines = RuleLines()
        self.legend = dict(run.env.spec.glyph_names)
        self.keep_last_frame = keep_last_frame
        """Print the last frame once the live screen is gone, for the scrollback."""
        self._live: Optional[Live] = None
        self._last_draw = 0.0
        self.quitting = False
        """Set once the person asked to quit (or the terminal went away)."""

    # --- the loop ---------------------------------------------------------------------------
    def loop(self) -> None:
        """Run until the step budget is spent or the person quits."""
        with Live(console=self.console, screen=True, auto_refresh=False,
                  redirect_stdout=False, redirect_stderr=False) as live:
            self._live = live
            self.draw()
            while not self.quitting and not self._spent():
                if self.state.running:
                    self._run_one()
                else:
                    self._wait_for_key()
        self._live = None
        if self.keep_last_frame:
            self.console.print(self.frame())

    def _spent(self) -> bool:
        return self.steps is not None and self.run.result.steps >= self.steps

    def _run_one(self) -> None:
        self.run.step()
        now = time.perf_counter()
        last = self._spent()
        if self.delay or last or now - self._last_draw >= FRAME_SECONDS:
            self.draw()
        if self.keys is None:
            if self.delay:
                time.sleep(self.delay)
            return
        key = self._read(self.delay)
        if key is not None:
            self.state.running = False
            if key in QUIT_KEYS:
                self.press(key)
            self.draw()

    def _wait_for_key(self) -> None:
        if self.keys is None:  # nobody to wait for
            self.state.running = True
            return
        size = self.console.size
        key = self._read(IDLE_SECONDS)
        if key is None:
            if self.console.size != size:
                self.draw()
            return
        self.press(key)
        if not self.quitting:
            self.draw()

    def _read(self, timeout: float) -> Optional[str]:
        try:
            return terminal.read_key(self.keys, timeout=timeout)
        except EOFError:  # the terminal went away: nobody is left to watch
            self.quitting = True
            return None

    # --- keys -------------------------------------------------------------------------------
    def press(self, key: str) -> None:
        """Act on one key of a paused view."""
        state = self.state
        state.message = ""
        if key == "ctrl-c":  # as an interrupt: the run says so, as it would unattended
            self.quitting = self.run.result.interrupted = True
        elif key == "ctrl-d":
            self.quitting = True
        elif state.screen == "rules":
            self._page_key(key)
        elif state.screen == "keys":
            state.screen = "main"
        elif state.awaiting_direction:
            state.awaiting_direction = False
            self._imagine(key)
        else:
            self._main_key(key)

    def _main_key(self, key: str) -> None:
        state = self.state
        lowered = key.lower() if len(key) == 1 else key
        if lowered in QUIT_KEYS:
            self.quitting = True
        elif lowered in STEP_KEYS:
            self._step(None)
        elif lowered in MOVE_KEYS:
            self._step(MOVE_KEYS[lowered])
        elif lowered == "i":
            state.awaiting_direction = True
            state.message = "imagine which action? w a s d or an arrow"
        elif lowered == "p":
            self._walk_plan()
        elif lowered == "r":
            state.screen, state.page = "rules", 0
        elif lowered == "c":
            state.running = True
            state.imagined = state.plan_step = None
        elif lowered == "k":
            state.message = (f"knowledge saved to {self.save()}" if self.save
                             else "saving is off (--no-save)")
        elif lowered == "?":
            state.screen = "keys"
        elif lowered == "escape":
            state.imagined = state.plan_step = None
        else:
            state.message = f"'{key}' does nothing here; ? lists the keys"

    def _step(self, action: Optional[str]) -> None:
        state = self.state
        if action is not None and action not in self.run.env.spec.actions:
            state.message = f"this level has no action '{action}'"
            return
        state.imagined = state.plan_step = None
        self.run.step(action)
        if self._spent():
            state.message = "that was the last step"

    def _imagine(self, key: str) -> None:
        action = MOVE_KEYS.get(key.lower() if len(key) == 1 else key)
        if action is None or action not in self.run.env.spec.actions:
            self.state.message = "nothing imagined: that key is no action here"
            return
        self.state.imagined, self.state.plan_step = action, None

    def _walk_plan(self) -> None:
        state = self.state
        plan = self.run.next_decision().plan
        state.imagined = None
        following = 0 if state.plan_step is None else state.plan_step + 1
        if following >= len(plan):
            state.plan_step = None
            state.message = "back at the end of the plan"
        else:
            state.plan_step = following

    def _page_key(self, key: str) -> None:
        state = self.state
        if key in NEXT_PAGE_KEYS:
            state.page += 1
        elif key in PREVIOUS_PAGE_KEYS:
            state.page = max(state.page - 1, 0)
        elif key in BACK_KEYS:
            state.screen = "main"

    # --- drawing ----------------------------------------------------------------------------
    def draw(self) -> None:
        if self._live is None:
            return
        self._last_draw = time.perf_counter()
        self._live.update(self.frame(), refresh=True)

    def frame(self):
        """The renderable for the current screen, fitted to the terminal."""
        width, height = self.console.size
        state = self.state
        if state.screen == "rules":
            lines = self.rule_lines.lines(self.run.agent.knowledge)
            per_page = max(height - 2, 1)
            state.page = min(state.page, max((len(lines) - 1) // per_page, 0))
            return rules_page(lines, state.page, per_page, PAGE_BINDINGS)
        if state.screen == "keys":
            return keys_screen(KEY_LIST, (("any key", "back"),))
        return live_frame(self.snapshot(), width, height)

    def snapshot(self) -> RunSnapshot:
        return snapshot_of(self.run, self.legend, self.rule_lines, self.state,
                           interactive=self.keys is not None)


def snapshot_of(run: AgentRun, legend: dict[str, str], rule_lines: Optional[RuleLines],
                state: Optional[ViewState] = None, interactive: bool = False,
                decision: Optional[Decision] = None) -> RunSnapshot:
    """What a frame shows of ``run`` now: the world, the agent's map, and what the agent will
    do next (or ``decision``), with its plan's end (or the plan step or imagined action
    ``state`` asks for); the rules only given ``rule_lines``."""
    state = state or ViewState()
    env, agent, result = run.env, run.agent, run.result
    decision = decision or run.next_decision()
    predicted: Optional[Prediction] = decision.final
    title = "plan ends in"
    if state.imagined is not None:
        predicted = agent.imagine(state.imagined)
        title = f"imagined {ARROW_NAMES.get(state.imagined, state.imagined)}: " + \
            _outlook(predicted)
    elif state.plan_step is not None and state.plan_step < len(decision.plan):
        predicted = agent.imagine_plan(decision.plan)[state.plan_step]
        title = f"plan step {state.plan_step + 1} of {len(decision.plan)}: " + \
            _outlook(predicted)
    observation = run.observation
    window = (observation.origin[0], observation.origin[1], len(observation.window),
              max((len(row) for row in observation.window), default=0))
    world = getattr(env, "render_rows", None)
    belief = tuple(agent.belief.rows())
    if interactive:
        bindings = RUNNING_BINDINGS if state.running else MAIN_BINDINGS
    else:
        bindings = ()
    last_events = run.last.outcome.events if run.last else ()
    return RunSnapshot(
        level=env.spec.name, step=result.steps, score=run.score,
        value_names=env.spec.value_names, values=observation.values,
        behaviour=decision.behaviour, plan=decision.plan,
        rules=len(agent.knowledge.rules), steps_per_second=result.steps_per_second,
        world=tuple(world()) if world else belief, belief=belief,
        predicted=tuple(agent.rows_of(predicted)), legend=legend, events=last_events,
        value_labels=value_labels(env.spec),
        episode=result.episodes, timesteps=result.timesteps, certainty=decision.certainty,
        window=window,
        predicted_title=title,
        rule_lines=rule_lines.lines(agent.knowledge, RULES_SHOWN) if rule_lines else (),
        log=tuple(list(run.log)[-8:]), message=state.message, bindings=bindings)


def plain_snapshot(stepper: AgentRun) -> RunSnapshot:
    """A text frame of the step just taken: the world and map after it, the plan it
    followed."""
    return snapshot_of(stepper, dict(stepper.env.spec.glyph_names), None,
                       decision=stepper.last.decision)


def value_labels(spec) -> dict[tuple[str, int], str]:
    return {(name, value): label for name, value, label in spec.value_labels}


def _outlook(predicted: Optional[Prediction]) -> str:
    if predicted is None:
        return "no change foreseen"
    reward = f", reward {predicted.reward:+d}" if predicted.reward else ""
    return f"certainty {predicted.certainty:.2f}{reward}"


ARROW_NAMES = {"left": "← left", "right": "→ right", "up": "↑ up", "down": "↓ down",
               "stay": "· stay"}
