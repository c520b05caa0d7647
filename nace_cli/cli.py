"""The ``nace`` command: parses arguments, builds a config, calls the library, renders."""

from __future__ import annotations

import functools
import inspect
from contextlib import contextmanager
import json
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterator, Optional

import typer

from nace_cli.agent.config import AgentConfig
from nace_cli.atomic import check_output, write_atomic
from nace_cli.errors import LevelError, MissingExtraError, NaceError
from nace_cli.study.plotting import IMAGE_SUFFIXES, check_image_output, save_image, text_chart
from nace_cli.study.reference import ReferenceConfig
from nace_cli.targets import TARGET_HELP, new_agent, open_target
from nace_cli.world.generate import KINDS as GENERATED_KINDS
from nace_cli.world.level import resolve_level, shipped_level_names

if TYPE_CHECKING:
    from rich.console import Console

    from nace_cli.agent.knowledge_file import SavedKnowledge
    from nace_cli.runner import AgentRun

# What only some commands need (the agent and numpy, the live view, the evaluation) is
# imported by those commands, so that `nace levels` or `--help` answers at once.

app = typer.Typer(
    help="NACE, the Non-Axiomatic Causal Explorer: an agent that learns ASCII grid worlds "
         "from scratch by inducing causal rules, and plans with them.",
    no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)

LEVEL_HELP = "A level file, or the name of a shipped level (see `nace levels`)."
WIDE_OUTPUT = 200
"""Columns of a table printed to a file or a pipe, where no terminal says how wide."""


def reports_errors(command: Callable) -> Callable:
    """Turn a NaceError into one line on stderr and exit code 2, never a traceback."""
    @functools.wraps(command)
    def run(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except NaceError as error:
            typer.echo(f"nace: error: {error}", err=True)
            raise typer.Exit(2) from None
    return run


@app.command("levels")
@reports_errors
def levels_command() -> None:
    """List the shipped levels: name, size, objects and description."""
    rows = [("name", "size", "objects", "description")]
    for name in shipped_level_names():
        level = resolve_level(name)
        objects = ", ".join(kind for kind in level.object_names() if kind not in ("free", "agent"))
        rows.append((name, f"{level.width} x {level.height}", objects, level.description))
    # plain text, not a Rich table: importing Rich takes longer than the rest of the command
    for line in text_table(rows, shutil.get_terminal_size((100, 24)).columns):
        print(line)


def text_table(rows: list[tuple[str, ...]], width: int, widest: int = 30) -> list[str]:
    """``rows`` (the first the column names) as lines of aligned columns, a rule under the
    names. A column is at most ``widest`` characters wide, the last one what is left of
    ``width`` (at least 20); longer cells wrap within their column."""
    import textwrap

    widths = [min(widest, max(len(row[column]) for row in rows))
              for column in range(len(rows[0]) - 1)]
    widths.append(max(20, width - 1 - sum(widths) - 2 * len(widths)))
    lines = []
    for number, row in enumerate(rows):
        cells = [textwrap.wrap(cell, size) or [""] for cell, size in zip(row, widths)]
        for depth in range(max(len(cell) for cell in cells)):
            lines.append("  ".join((cell[depth] if depth < len(cell) else "").ljust(size)
                                   for cell, size in zip(cells, widths)).rstrip())
        if number == 0:
            lines.append("-" * (sum(widths) + 2 * (len(widths) - 1)))
    return lines


@app.command("play")
@reports_errors
def play_command(
    level: str = typer.Argument(..., help=LEVEL_HELP),
    seed: int = typer.Option(0, help="Seed of the world's random generator."),
    slippery: Optional[float] = typer.Option(
        None, min=0.0, max=1.0, help="Probability that an action is replaced by a random one."),
) -> None:
    """Play a level yourself in an interactive terminal, one key per step.

    Arrow keys or w/a/s/d move; space waits where the level has a 'stay' action.

    r restarts the episode; q or Ctrl-C quits and prints the steps and score.

    The screen shows the whole map, the score and inventory, the step and the latest events.
    """
    loaded = resolve_level(level)
    from nace_cli.ui.play import play_level

    play_level(loaded, seed=seed, slippery=slippery)


SEED = typer.Option(0, min=0, help="Seed of the world and the agent: same seed, same run.")
SAVE = typer.Option(None, help="Where to save the knowledge (default: .nace/LEVEL.json).")
LOAD = typer.Option(None, help="Start from saved knowledge, and go on.")
NO_SAVE = typer.Option(False, "--no-save", help="Do not save the knowledge.")
SLIPPERY = typer.Option(None, min=0.0, max=1.0,
                        help="Probability that an action is replaced by a random one.")
ACTIONS = typer.Option(
    None, "--actions", metavar="MODE",
    help="MiniGrid targets: the action mode. moves (four moves that pick up and open doors "
         "where that can matter), moves+drop (and drop-DIRECTION), explicit (moves only "
         "move; pickup-, drop- and toggle-DIRECTION), auto (default: moves+drop where the "
         "layout holds more than one object that can be carried, else moves); any of them "
         "+stay adds stay, a quarter turn where the agent stands.")


def _switch(name: str, help: str) -> tuple[object, object]:
    """An agent switch as an option: ``--NAME/--no-NAME``, its default the config's (None: as
    the level says)."""
    default = getattr(AgentConfig, name)
    flag = name.replace("_", "-")
    return (bool if default is not None else Optional[bool],
            typer.Option(default, f"--{flag}/--no-{flag}", help=help))


_OPTIONS: dict[str, object] = {
    "horizon": (int, typer.Option(AgentConfig.horizon, min=1, help="Deepest plan searched.")),
    "queue_bound": (int, typer.Option(AgentConfig.queue_bound, min=1,
                                      help="Most states waiting in the planner's queue.")),
    "max_states": (int, typer.Option(AgentConfig.max_states, min=1,
                                     help="Most predicted states one search visits.")),
    "deep_searches": (
        "Search again with --deep-factor times the budget before exploring, where the search "
        "ran out of it with nothing found, where the world does not move by itself."),
    "deep_past_strands": (
        "With --deep-searches: search deeper also where the only gain found strands another "
        "object."),
    "deep_in_moving_worlds": (
        "With --deep-searches: search deeper also where the world moves by itself (a cat)."),
    "deep_only_for_gains": (
        "With --deep-searches: search deeper only where the rules could bring about a gain "
        "from the map as it is."),
    "bold_in_moving_worlds": (
        "With --cautious-experiments: after a cautious search cut short with nothing, search "
        "without caution also where the world moves by itself."),
    "brief_curiosity": (
        "Where no rule foresees a gain, stop a search at --curious-states states once it has "
        "an experiment worth making."),
    "brief_in_moving_worlds": (
        "With --brief-curiosity: where the world moves by itself, stop also a search that "
        "could find a gain, once it has an experiment and --curious-states states, at the end "
        "of the depth it is searching."),
    "brief_exploring": (
        "Where the last search reached every state and found nothing but places to explore, "
        "and nothing has changed since, stop at the first place as stale as any can be."),
    "curious_states": (int, typer.Option(
        AgentConfig.curious_states, min=1,
        help="With --brief-curiosity: the states a search with nothing to gain stops at.")),
    "deep_factor": (int, typer.Option(AgentConfig.deep_factor, min=1,
                                      help="With --deep-searches: how many times the budget.")),
    "deep_wait": (int, typer.Option(
        AgentConfig.deep_wait, min=1,
        help="With --deep-searches: steps before a deeper search that found nothing is made "
             "again under the same rules.")),
    "threshold": (float, typer.Option(AgentConfig.threshold, min=0.0, max=1.0,
                                      help="Truth expectation a rule needs to be used.")),
    "world_curiosity": "Also plan toward uncertain changes the agent does not cause.",
    "encounter_curiosity": (
        "Be curious about the world's changes where the agent stands in their way."),
    "encounters_in_the_way": (
        "With --encounter-curiosity: unsure where the agent stands in an object's way even "
        "when another of its rules foresees its cell emptying."),
    "stale_after_gain": "After a gain, explore the nearest cell not seen since, not the stalest.",
    "agent_persists": "A step toward an unseen cell that foresees the agent nowhere is unsure.",
    "untried_arrivals": (
        "With --agent-persists: a value never walked into counts as a cell not seen yet."),
    "stays_unless_placed": (
        "With --agent-persists: a step that puts the agent nowhere known leaves it in place."),
    "borrowed_loads": (
        "Foresee, unsure, an action with no rule under what the agent carries by its rules "
        "under another load."),
    "shared_turns": "Weigh a rule's quarter turns with it at every step.",
    "curious_sights": (
        "Of curious plans equally unsure and not much longer, take the one that would bring "
        "the most cells not seen into view per timestep."),
    "sight_window": (int, typer.Option(AgentConfig.sight_window, min=0, help=(
        "With --curious-sights: steps longer than the shortest a curious plan may be."))),
    "sight_margin": (float, typer.Option(AgentConfig.sight_margin, min=1.0, help=(
        "With --curious-sights: how many times as much it must show as the shortest."))),
    "sights_unstick": (
        "Drop no rules at random after a step that changed nothing but showed cells never "
        "seen."),
    "safe_babble": "With no plan, act at random among the actions foreseen to lose nothing.",
    "weakest_loss_babble": (
        "With --safe-babble: where every action is foreseen to lose, babble one whose loss "
        "is the least established."),
    "paid_shortcuts": "Go to a gain through a certain loss when the steps saved are worth more.",
    "cautious_experiments": (
        "Never move an object for good out of curiosity (a ball against a wall)."),
    "wary_experiments": (
        "Make a first contact (a box's first push) from a side where it could be undone."),
    "wary_pushes": (
        "With --wary-experiments: push an object a new way only where it could be pushed "
        "back."),
    "spare_other_gains": (
        "With --cautious-experiments: make a gain that leaves another object with no gain in "
        "reach only where there is no other."),
    "shared_targets": (
        "With --spare-other-gains: also where it leaves the other objects fewer gains to "
        "share between them (two boxes, one target)."),
    "brief_objectives": (
        "Learn from a step foreseen to meet the objective as foreseen where the objective "
        "is: the level takes it away, not the action."),
    "behind_blockers": "When an object stops the agent, learn what stands behind it too.",
    "known_say_more": (
        "Make no correction where a rule known from before says more and was only left out."),
    "kin_behind_blockers": (
        "With --behind-blockers: also where that is another of its kind (a box behind a box), "
        "unless the map is mostly made of it."),
    "keep_unchanged_plans": (
        "Follow the last plan without a new search while its rules and the world are as it "
        "foresaw."),
    "cheap_ties": "Of plans equally short, take the one whose steps have cost fewer timesteps.",
    "recall_layouts": (
        "An episode that begins as the last one did starts from the map the last one first "
        "saw."),
    "recall_constants": (
        "Begin an episode believing of each cell what it held when first seen in every "
        "episode before, where that was always the same."),
    "skip_cut_short": "Learn nothing from a step on which the episode's time ran out.",
    "skip_unfinished": "Learn no rule from a step the environment did only part of.",
    "learn_no_change": "Learn from an action it has no rule for yet even when nothing changes.",
    "rival_evidence": "A new rule starts with its rivals' confirmations as evidence against it.",
    "explain_slips": (
        "Learn nothing from a step that went as another action would have made it go."),
    "slips_excuse": (
        "With --explain-slips and --doubt-overdue-plans: a step taken for a slip does not "
        "make a plan to a gain overdue."),
    "doubt_under_noise": (
        "Once slips are seen, rely on a rule only when its confirmations cannot all be slips "
        "(see --fluke-odds)."),
    "fluke_odds": (float, typer.Option(
        AgentConfig.fluke_odds, min=0.0, max=1.0,
        help="With --doubt-under-noise: how unlikely it must be that all of a rule's "
             "confirmations were slips.")),
    "vouched_moves": (
        "With --doubt-under-noise: rely at once on a rule made or confirmed on a step that "
        "moved the agent the way its action is named after."),
    "vouched_outcomes": (
        "With --vouched-moves: rely at once too on a rule made or confirmed on a step no slip "
        "could have brought about."),
    "slips_by_moves": (
        "With --explain-slips, once a slip is seen: a step that moved the agent as another "
        "action usually does is a slip too."),
    "wary_of_slips": (
        "Once slips are seen: of plans equally short, take the one passing the fewest losses "
        "a slip could bring about."),
    "wayless_slips": (
        "With --slips-by-moves: an action named after no way (stay) that kept the agent in "
        "place counts that against a move it made."),
    "slips_as_done": (
        "With --explain-slips: learn from a slip that gained or lost as a step of the action "
        "it went as."),
    "still_slips": (
        "With --explain-slips, once a slip is seen: a certain move that left the agent where "
        "it was is a slip too if another action certainly foresees it staying."),
    "off_line_slips": (
        "With --explain-slips: a move that took the agent one cell another way than it is "
        "named after is a slip, from the first step, and the move it went as."),
    "blocked_destinations": (
        "A payoff beside an object is learned for every move ending where the agent was seen "
        "to end its move."),
    "own_line_only": (
        "Make no rule for the agent's cell from a step where a change behind it took the agent "
        "in."),
    "explained_values": (
        "Where a step lost as foreseen, make no rule about the agent from changes beside "
        "its line."),
    "unpaid_corrections": (
        "A correction of what was foreseen beside the agent's line takes on no change of "
        "the values."),
    "rotations": "Rotated rule variants (default: the level's).",
    "action_independence": (
        "Copies of external-change rules for every action (default: the level's)."),
    "spatial_equivariance": "Rules apply anywhere; off: each rule only where it was learned.",
    "attentional_bias": (
        "Learn from changed or mispredicted cells only; off: from every seen cell."),
    "state_tracking": "Remember cells outside the view; off: only the current window is known.",
}
"""Each of the agent's parameters: its type and option, or for a switch its help alone."""
AGENT_OPTIONS: dict[str, tuple[object, object]] = {
    name: _switch(name, given) if isinstance(given, str) else given
    for name, given in _OPTIONS.items()}
"""The agent's parameters as options, declared once for every command that runs the agent."""
PAPER = typer.Option(
    False, "--paper",
    help="The paper's agent: every addition beyond the paper that has a switch turned off "
         "(over the switches given; docs/agent.md lists the additions without a switch).")
AGENT = AgentConfig()
"""Stands for the agent's options in a command's signature (see :func:`takes_agent_options`)."""


def takes_agent_options(command: Callable) -> Callable:
    """Give ``command`` the options of :data:`AGENT_OPTIONS` in place of its ``agent_config``
    parameter, and call it with the config they make."""
    signature = inspect.signature(command)
    kept = [p for p in signature.parameters.values() if p.name != "agent_config"]
    added = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=option,
                               annotation=annotation)
             for name, (annotation, option) in AGENT_OPTIONS.items()]
    added.append(inspect.Parameter("paper", inspect.Parameter.KEYWORD_ONLY, default=PAPER,
                                   annotation=bool))

    @functools.wraps(command)
    def run(*args, **kwargs):
        settings = {name: kwargs.pop(name) for name in AGENT_OPTIONS if name in kwargs}
        config = AgentConfig(**settings)
        if kwargs.pop("paper", False):
            config = config.as_paper()
        return command(*args, agent_config=config, **kwargs)

    run.__signature__ = signature.replace(parameters=kept + added)
    annotations = dict(getattr(command, "__annotations__", {}))
    annotations.pop("agent_config", None)
    run.__annotations__ = annotations
    return run


@dataclass
class Setup:
    """A run ready to start: its world, its agent, and where its knowledge goes."""

    level_name: str
    config: AgentConfig
    stepper: AgentRun
    saved: Optional[SavedKnowledge]
    target: Optional[Path]

    def save(self) -> Optional[str]:
        """Save what the agent knows now to the target; gives the path, or None if off."""
        if self.target is None:
            return None
        from nace_cli.agent import knowledge_file

        agent = self.stepper.agent
        earlier = self.saved.steps if self.saved else 0
        knowledge_file.save(knowledge_file.snapshot(
            self.level_name, agent.knowledge, agent.focus, self.config,
            earlier + self.stepper.result.steps), self.target)
        return str(self.target)


def _set_up(level: str, seed: int, save: Optional[Path], load: Optional[Path], no_save: bool,
            slippery: Optional[float], actions: Optional[str],
            config: AgentConfig) -> Setup:
    """The level, the saved knowledge, where the knowledge goes, and a started run."""
    from nace_cli.agent import knowledge_file
    from nace_cli.runner import AgentRun

    opened = open_target(level, slippery, actions)
    saved = knowledge_file.load(load, opened.name) if load else None
    target = None if no_save else (save or load or knowledge_file.default_path(opened.name))
    if target is not None and target != load:
        knowledge_file.check_writable(target, opened.name)
    agent = new_agent(opened, config, seed, saved)
    return Setup(opened.name, config, AgentRun(opened.env, agent, seed), saved, target)


@app.command("run")
@reports_errors
@takes_agent_options
def run_command(
    level: str = typer.Argument(..., help=TARGET_HELP),
    steps: int = typer.Option(300, min=1, help="Steps to run."),
    seed: int = SEED,
    headless: bool = typer.Option(False, "--headless",
                                  help="No map view: a progress bar, then a summary."),
    json_output: bool = typer.Option(False, "--json",
                                     help="Print exactly one JSON object at the end."),
    save: Optional[Path] = SAVE,
    load: Optional[Path] = LOAD,
    no_save: bool = NO_SAVE,
    delay: float = typer.Option(0.1, min=0.0,
                                help="Seconds to wait after each step in the live view; 0: "
                                     "as fast as it can go (drawing at most 30 frames a "
                                     "second)."),
    slippery: Optional[float] = SLIPPERY,
    actions: Optional[str] = ACTIONS,
    agent_config: AgentConfig = AGENT,
) -> None:
    """Let the NACE agent learn a level: observe, learn, plan, act, for --steps steps.

    On a terminal it shows the world, the agent's map, the end of its plan, the rules it
    learned and what happened, live; any key pauses it and gives the keys of `nace step`.
    Elsewhere it prints plain text frames. What it learned is saved at the end (and on
    Ctrl-C) as a knowledge file.
    """
    from rich.console import Console

    from nace_cli.runner import summary
    from nace_cli.ui.live import plain_snapshot
    from nace_cli.ui.run_view import plain_frame, summary_table

    setup = _set_up(level, seed, save, load, no_save, slippery, actions, agent_config)
    console = Console(stderr=json_output)
    stepper = setup.stepper
    if json_output:
        stepper.run(steps)
    elif headless:
        _with_progress(console, stepper, steps)
    elif not console.is_terminal:
        stepper.run(steps, lambda _: typer.echo(plain_frame(plain_snapshot(stepper))))
    else:
        _watch(console, stepper, setup, steps=steps, delay=delay, paused=False)
    result = stepper.finish()
    figures = summary(result, len(stepper.agent.knowledge.rules))
    saved_to = setup.save()
    if saved_to:
        figures["knowledge"] = saved_to
    if json_output:
        typer.echo(json.dumps(figures))
    else:
        console.print(summary_table({k: v for k, v in figures.items() if k != "knowledge"},
                                    saved_to))
    if result.interrupted:
        raise typer.Exit(130)


@app.command("step")
@reports_errors
@takes_agent_options
def step_command(
    level: str = typer.Argument(..., help=TARGET_HELP),
    seed: int = SEED,
    save: Optional[Path] = SAVE,
    load: Optional[Path] = LOAD,
    no_save: bool = NO_SAVE,
    delay: float = typer.Option(0.1, min=0.0,
                                help="Seconds between steps while running continuously (c)."),
    slippery: Optional[float] = SLIPPERY,
    actions: Optional[str] = ACTIONS,
    agent_config: AgentConfig = AGENT,
) -> None:
    """Step the NACE agent by hand, in an interactive terminal.

    space or enter: one step of the agent's own. w/a/s/d or arrows: take that action for it
    (it learns from it as from its own). i then a direction: the predicted outcome of that
    action, without acting. p: walk through the plan's predicted states. r: all rules, paged.
    c: run until any key. k: save the knowledge. ?: the keys. q or Ctrl-C: quit.

    The knowledge is saved on quit (unless --no-save).
    """
    from rich.console import Console

    from nace_cli.runner import summary
    from nace_cli.ui import terminal
    from nace_cli.ui.run_view import summary_table

    setup = _set_up(level, seed, save, load, no_save, slippery, actions, agent_config)
    console = Console()
    terminal.require_terminal(sys.stdin, console.file, command="nace step")
    _watch(console, setup.stepper, setup, steps=None, delay=delay, paused=True)
    result = setup.stepper.finish()
    saved_to = setup.save()
    figures = summary(result, len(setup.stepper.agent.knowledge.rules))
    console.print(summary_table(figures, saved_to))
    if result.interrupted:
        raise typer.Exit(130)


def _watch(console: Console, stepper: AgentRun, setup: Setup, *, steps: Optional[int],
           delay: float, paused: bool) -> None:
    """The live view; with a keyboard on stdin, also its keys. Ctrl-C ends it as a quit."""
    from nace_cli.ui import terminal
    from nace_cli.ui.live import Watch

    def watch(keys: Optional[int]) -> None:
        Watch(stepper, console, delay=delay, keys=keys, steps=steps, paused=paused,
              save=setup.save, keep_last_frame=not paused).loop()

    try:
        if terminal.is_terminal(sys.stdin):
            with terminal.raw_keys(sys.stdin) as keys:
                watch(keys)
        else:
            watch(None)
    except KeyboardInterrupt:
        stepper.result.interrupted = True


@contextmanager
def _score_progress(console: Console, name: str, steps: int) -> Iterator[Callable]:
    """A transient progress bar of steps and score; gives ``update(step, score)``."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, \
        TimeElapsedColumn

    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("score {task.fields[score]}"), TimeElapsedColumn(),
                  console=console, transient=True) as progress:
        task = progress.add_task(name, total=steps, score=0)
        yield lambda step, score: progress.update(task, completed=step, score=score)


def _with_progress(console: Console, stepper: AgentRun, steps: int) -> None:
    with _score_progress(console, stepper.env.spec.name, steps) as update:
        stepper.run(steps, lambda report: update(report.step, report.score))


@app.command("rules")
@reports_errors
def rules_command(
    path: Optional[Path] = typer.Argument(
        None, help="A knowledge file (default: the most recently saved one in .nace/)."),
    dump: bool = typer.Option(False, "--dump", help="Print the rules (the default)."),
    json_output: bool = typer.Option(False, "--json", help="Machine-readable output."),
    action: Optional[str] = typer.Option(None, help="Only rules of this action."),
    min_expectation: float = typer.Option(0.0, min=0.0, max=1.0,
                                          help="Only rules with at least this truth expectation."),
) -> None:
    """Print learned rules in the paper's notation, grouped by action, best first, each with
    its truth value (frequency, confidence) and evidence counts."""
    from nace_cli.agent import knowledge_file

    source = path or knowledge_file.latest()
    saved = knowledge_file.load(source)
    chosen = [(rule, evidence) for rule, evidence in saved.knowledge.rules.items()
              if (action is None or rule.action == action)
              and evidence.expectation >= min_expectation]
    chosen.sort(key=lambda item: (item[0].action, -item[1].expectation, item[0]))
    if json_output:
        typer.echo(json.dumps({
            "file": str(source), "level": saved.level, "steps": saved.steps,
            "rules": [dict(knowledge_file.rule_to_json(rule, evidence),
                           notation=rule.notation(), frequency=round(evidence.frequency, 4),
                           confidence=round(evidence.confidence, 4),
                           expectation=round(evidence.expectation, 4))
                      for rule, evidence in chosen]}))
        return
    typer.echo(f"# {len(chosen)} of {len(saved.knowledge.rules)} rules of level "
               f"'{saved.level}' after {saved.steps} steps ({source})")
    current = None
    for rule, evidence in chosen:
        if rule.action != current:
            current = rule.action
            typer.echo(f"\n## ^{current}")
        typer.echo(f"{rule.notation()} ({evidence.frequency:.2f}, {evidence.confidence:.2f}) "
                   f"w+={evidence.positive} w-={evidence.negative}")


@app.command("eval")
@reports_errors
@takes_agent_options
def eval_command(
    target: str = typer.Argument(..., help=TARGET_HELP),
    timesteps: int = typer.Option(1000, min=1, help="Environment timesteps per run."),
    runs: int = typer.Option(10, min=1, help="Independent runs, each from no knowledge."),
    seed: int = typer.Option(1, min=0, help="Seed of the first run; run k uses SEED + k - 1."),
    jobs: int = typer.Option(1, min=1, help="Runs at a time, in separate processes; the "
                                            "numbers do not depend on it."),
    out: Optional[Path] = typer.Option(
        None, help="Write one CSV row per finished episode here (missing folders are made; "
                   "an existing file must be an evaluation CSV)."),
    slippery: Optional[float] = SLIPPERY,
    actions: Optional[str] = ACTIONS,
    agent_config: AgentConfig = AGENT,
    json_output: bool = typer.Option(False, "--json",
                                     help="Print exactly one JSON object: the summary."),
) -> None:
    """Measure the agent the paper's way: RUNS runs from no knowledge, TIMESTEPS environment
    timesteps each (every MiniGrid turn, toggle and pick-up is one).

    The summary gives the mean and sample standard deviation over runs of the run's figure:
    the mean episode reward in the second half of the budget where episodes end (MiniGrid's
    own reward, or a level's reward sum), the reward gained in that half where they never
    end. Also the timesteps to the first success, the episodes finished and the wall time.
    """
    from rich.console import Console

    from nace_cli.study.evaluation import EvalSettings, Terminated, check_csv_output, \
        check_target, run_evaluation, write_csv
    from nace_cli.ui.eval_view import eval_table, progress_bar

    settings = EvalSettings(target, timesteps, runs, seed, agent_config, slippery, actions)
    check_target(settings)
    if out is not None:
        check_csv_output(out)
    console = Console(stderr=True)
    try:
        with progress_bar(console, settings,
                          disable=json_output or not console.is_terminal) as advance:
            evaluation = run_evaluation(settings, jobs=jobs, on_progress=advance)
    except Terminated:
        typer.echo("nace: terminated; nothing written", err=True)
        raise typer.Exit(143) from None
    except KeyboardInterrupt:
        typer.echo("nace: interrupted; nothing written", err=True)
        raise typer.Exit(130) from None
    written, failure = None, None
    if out is not None:
        try:
            write_csv(evaluation.outcomes, out)
            written = str(out)
        except NaceError as error:
            failure = error
    if json_output:
        typer.echo(json.dumps(dict(evaluation.summary.to_json(), csv=written)))
    else:
        Console().print(eval_table(evaluation.summary, written))
    if failure is not None:
        raise failure


@app.command("sweep")
@reports_errors
def sweep_command(
    spec: Path = typer.Argument(..., help="The sweep's spec, a TOML file (docs/sweeps.md)."),
    out: Optional[Path] = typer.Option(
        None, help="The CSV: the rows of `nace eval --out`, with a column for the target and "
                   "each setting (default: SPEC's name with .csv, here). Its state is kept "
                   "beside it, in OUT.sweep.json."),
    jobs: int = typer.Option(1, min=1, help="Runs at a time: worker processes, or the CPUs of "
                                            "a local Ray; the rows do not depend on it."),
    backend: str = typer.Option("local", help="local (a process pool) or ray (Ray tasks; "
                                              "needs the ray extra)."),
    address: Optional[str] = typer.Option(
        None, help="With --backend ray: the Ray cluster to run on (default: a Ray of its own "
                   "on this machine, with JOBS CPUs)."),
    restart: bool = typer.Option(False, "--restart",
                                 help="Start over, dropping what an earlier sweep into OUT "
                                      "finished."),
    json_output: bool = typer.Option(False, "--json",
                                     help="Print exactly one JSON object: the summary."),
) -> None:
    """Run the evaluation of `nace eval` over a grid of targets, settings and seeds.

    Each finished run is saved as it ends, so a sweep stopped in any way loses only the runs
    it was in the middle of: the same command again runs the rest. The summary gives, per
    cell (a target under one combination of settings), the mean and sample standard deviation
    over its runs of the run's figure, as `nace eval` has it.
    """
    import time

    from rich.console import Console

    from nace_cli.study.pool import Terminated
    from nace_cli.study.sweep import load_spec, open_state, run_sweep, summarise, \
        summary_json
    from nace_cli.ui.eval_view import sweep_progress, sweep_table

    if backend not in ("local", "ray"):
        raise NaceError(f"--backend: no backend '{backend}' (backends: local, ray)")
    if address is not None and backend != "ray":
        raise NaceError("--address names a Ray cluster: it needs --backend ray")
    sweep = load_spec(spec)
    out = out if out is not None else Path(spec.stem + ".csv")
    state = open_state(sweep, out, restart)
    if backend == "ray":
        from nace_cli.study.ray_backend import require_ray
        require_ray()
    console = Console(stderr=True)
    todo = len(sweep.runs()) - len(state.done())
    started = time.perf_counter()
    try:
        with sweep_progress(console, sweep, state.done(),
                            disable=json_output or not console.is_terminal) as (advance, ended):
            run_sweep(state, out, jobs, backend, address, advance, ended)
    except Terminated:
        typer.echo(f"nace: terminated; the finished runs are in {out}", err=True)
        raise typer.Exit(143) from None
    except KeyboardInterrupt:
        typer.echo(f"nace: interrupted; the finished runs are in {out}", err=True)
        raise typer.Exit(130) from None
    seconds = time.perf_counter() - started
    if json_output:
        typer.echo(json.dumps(dict(summary_json(state, seconds), ran=todo, csv=str(out))))
    else:
        shown = Console()
        if not shown.is_terminal:  # a log or a file: whole target names, not cut to 80
            shown = Console(width=WIDE_OUTPUT)
        shown.print(sweep_table(sweep, summarise(state), str(out), todo, seconds))
    failed = sum(1 for record in state.finished.values() if record.error is not None)
    if failed:
        typer.echo(f"nace: {failed} of {len(sweep.runs())} runs failed (the table gives the "
                   f"first error of each cell); the same command runs them again", err=True)
        raise typer.Exit(1)


@app.command("baseline")
@reports_errors
def baseline_command(
    algorithm: str = typer.Argument(..., help="ppo, a2c, dqn (Stable-Baselines3) or trpo "
                                              "(sb3-contrib)."),
    target: str = typer.Argument(..., help=TARGET_HELP),
    timesteps: int = typer.Option(100_000, min=1, help="Environment timesteps per run, "
                                                       "training included."),
    runs: int = typer.Option(1, min=1, help="Independent runs, each a new model."),
    seed: int = typer.Option(1, min=0, help="Seed of the first run; run k uses SEED + k - 1."),
    jobs: int = typer.Option(1, min=1, help="Runs at a time, in separate processes."),
    out: Optional[Path] = typer.Option(
        None, help="Write one CSV row per finished episode here, as `nace eval --out` does."),
    json_output: bool = typer.Option(False, "--json",
                                     help="Print exactly one JSON object: the summary."),
) -> None:
    """Train a deep-RL baseline on a target with the paper's hyperparameters and network, and
    measure it as `nace eval` measures the agent (needs the baselines extra).

    Every episode that ends within a run's budget is recorded while the model trains, so that
    `nace plot nace.csv ppo.csv` puts the two learning curves side by side. Ctrl-C writes the
    runs that had finished.
    """
    import time

    from rich.console import Console

    from nace_cli.study.baselines import BaselineSettings, check, train
    from nace_cli.study.evaluation import EvalSettings, check_csv_output, summarise, write_csv
    from nace_cli.study.pool import Terminated, signals_stop
    from nace_cli.ui.eval_view import eval_table, progress_bar

    settings = BaselineSettings(algorithm.lower(), target, timesteps, runs, seed)
    check(settings)
    if out is not None:
        check_csv_output(out)
    shown = EvalSettings(f"{settings.algorithm} on {target}", timesteps, runs, seed)
    console = Console(stderr=True)
    finished = []
    started = time.perf_counter()
    try:
        with signals_stop(), progress_bar(console, shown, disable=json_output
                                          or not console.is_terminal) as advance:
            train(settings, jobs, advance, finished.append)
    except KeyboardInterrupt as stop:
        code = 143 if isinstance(stop, Terminated) else 130
        finished.sort(key=lambda outcome: outcome.run)
        if out is not None and finished:
            write_csv(finished, out)
            typer.echo(f"nace: stopped; the {len(finished)} finished runs are in {out}",
                       err=True)
        else:
            typer.echo("nace: stopped; no run had finished, nothing written", err=True)
        raise typer.Exit(code) from None
    finished.sort(key=lambda outcome: outcome.run)
    summary = summarise(shown, finished, time.perf_counter() - started)
    if out is not None:
        write_csv(finished, out)
    if json_output:
        typer.echo(json.dumps(dict(summary.to_json(), algorithm=settings.algorithm,
                                   csv=None if out is None else str(out))))
    else:
        Console().print(eval_table(summary, None if out is None else str(out)))


@app.command("plot")
@reports_errors
def plot_command(
    files: list[Path] = typer.Argument(..., help="Evaluation CSV files (from `nace eval --out` "
                                                 "or `nace sweep`)."),
    out: Optional[Path] = typer.Option(
        None, help="Save the curves as an image (" + ", ".join(IMAGE_SUFFIXES) + "; needs the "
                   "plot extra; missing folders are made); without it, or without matplotlib, "
                   "a chart is drawn in the terminal."),
    bucket: int = typer.Option(100, min=1, help="Timesteps per point of a curve."),
    by: Optional[list[str]] = typer.Option(
        None, help="For a sweep's CSV: one curve per value of this column (a setting, the "
                   "target or the variant; give it again for more), pooling the runs of the "
                   "rest; default: one curve per cell."),
    where: Optional[list[str]] = typer.Option(
        None, help="For a sweep's CSV: only the rows where COLUMN=VALUE (give it again for "
                   "more), e.g. target=food."),
) -> None:
    """Learning curves, one line per file (per cell, or per value of --by, of a sweep's
    file): per BUCKET timesteps the mean episode reward over runs (for a level without episode
    ends, the reward gained in the bucket), with its spread (one sample standard deviation)."""
    from nace_cli.study.evaluation import learning_curve, read_results

    if out is not None:
        check_image_output(out)
    chosen = {}
    for condition in where or ():
        name, equals, value = condition.partition("=")
        if not equals or not name.strip():
            raise NaceError(f"--where {condition!r}: give COLUMN=VALUE, e.g. target=food")
        chosen[name.strip()] = value.strip()
    curves = {}
    for path in files:
        results = read_results(path)
        if not results.labels and (by or chosen):
            raise NaceError("has no columns to group or choose by: --by and --where are for "
                            "a sweep's CSV", path)
        groups = results.groups(by or None, chosen, path)
        if not groups:
            raise NaceError("no rows" + (" where " + ", ".join(where) if where else ""), path)
        for key, episodes in groups.items():
            shown = " ".join(f"{name}={value}" for name, value in key)
            label = (f"{path.stem} {shown}" if len(files) > 1 else shown) if key else path.stem
            while label in curves:
                label += "'"
            curves[label] = learning_curve(episodes, bucket)
    if out is not None:
        try:
            save_image(curves, out)
        except MissingExtraError as error:
            typer.echo(f"nace: note: {error}; drawing the chart here instead", err=True)
        else:
            typer.echo(f"curves saved to {out}")
            return
    for line in text_chart(curves, width=shutil.get_terminal_size((80, 24)).columns):
        typer.echo(line)


@app.command("generate")
@reports_errors
def generate_command(
    kind: str = typer.Argument(..., help="The kind of level: " + ", ".join(GENERATED_KINDS)
                               + "."),
    width: int = typer.Option(12, help="Columns, the border included."),
    height: int = typer.Option(7, help="Rows, the border included."),
    seed: int = typer.Option(1, min=0, help="Seed of the map: same arguments, same bytes."),
    out: Optional[Path] = typer.Option(
        None, help="Write the level file here (missing folders are made); default: stdout."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing --out file."),
    walls: Optional[int] = typer.Option(None, help="Walls scattered inside (default: by area)."),
    foods: Optional[int] = typer.Option(None, help="Food (food, food-with-cat, electric-fences)."),
    cats: Optional[int] = typer.Option(None, help="Cats (food-with-cat)."),
    keys: Optional[int] = typer.Option(None, help="Keys (keys-and-doors); fewer than doors is "
                                                  "allowed."),
    doors: Optional[int] = typer.Option(None, help="Doors, one per room (keys-and-doors)."),
    batteries: Optional[int] = typer.Option(None, help="Batteries in the rooms (keys-and-doors)."),
    eggs: Optional[int] = typer.Option(None, help="Eggs (egg-delivery)."),
    chickens: Optional[int] = typer.Option(None, help="Chickens (egg-delivery)."),
    balls: Optional[int] = typer.Option(None, help="Balls (soccer)."),
    fences: Optional[int] = typer.Option(None, help="Fence cells (electric-fences)."),
    boxes: Optional[int] = typer.Option(None, help="Boxes, each with its target (sokoban)."),
) -> None:
    """Make a new level of a shipped kind, with walls scattered inside; every map it makes
    can be solved (a search with the level's true physics finds a gain on it).

    Counts that a kind does not take are refused; those left out take a default that grows
    with the map. The file's header records the command that made it.
    """
    from nace_cli.world.generate import generate

    if out is not None:
        check_output(out, LevelError)
        if out.exists() and not force:
            raise LevelError("exists; give --force to overwrite it", out)
    text = generate(kind, width, height, seed, walls=walls, foods=foods, cats=cats, keys=keys,
                    doors=doors, batteries=batteries, eggs=eggs, chickens=chickens,
                    balls=balls, fences=fences, boxes=boxes)
    if out is None:
        typer.echo(text, nl=False)
        return
    write_atomic(out, lambda stream: stream.write(text), error=LevelError)
    typer.echo(f"level written to {out}", err=True)


@app.command("oracle")
@reports_errors
def oracle_command(
    level: str = typer.Argument(..., help=LEVEL_HELP),
    steps: int = typer.Option(300, min=1, help="Steps to run."),
    seed: int = typer.Option(0, min=0, help="Seed of the world: the same as `nace run`'s."),
    json_output: bool = typer.Option(False, "--json",
                                     help="Print exactly one JSON object at the end, with "
                                          "the keys of `nace run --json`."),
    horizon: int = typer.Option(ReferenceConfig.horizon, min=1, help="Deepest plan searched."),
    max_states: int = typer.Option(ReferenceConfig.max_states, min=1,
                                   help="Most states one search visits."),
    slippery: Optional[float] = SLIPPERY,
) -> None:
    """The all-knowing reference: play a level with its true physics and a full view, by
    breadth-first search over copies of the simulator's state to the nearest gain, searching
    again whenever the world is not as that search expected.

    It is the ceiling to read an agent's score against on the same level and seed.
    """
    from rich.console import Console

    from nace_cli.runner import summary
    from nace_cli.study.reference import run_reference
    from nace_cli.ui.run_view import summary_table
    from nace_cli.world.simulator import GridWorld

    world = GridWorld(resolve_level(level), slippery=slippery)
    console = Console(stderr=True)
    config = ReferenceConfig(horizon=horizon, max_states=max_states)
    if json_output or not console.is_terminal:
        result = run_reference(world, steps, seed, config)
    else:
        with _score_progress(console, world.spec.name, steps) as update:
            result = run_reference(world, steps, seed, config, update)
    figures = summary(result, 0)
    if json_output:
        typer.echo(json.dumps(figures))
    else:
        Console().print(summary_table(figures, None))
    if result.interrupted:
        raise typer.Exit(130)


def main(argv: Optional[list[str]] = None) -> None:
    """The ``nace`` command. A misused option or argument is one line on stderr and exit code
    2, like every other error, rather than a boxed usage message."""
    args = sys.argv[1:] if argv is None else argv
    try:
        code = app(args or ["--help"], prog_name="nace", standalone_mode=False)
    except typer.TyperException as error:  # what Typer reports on bad usage
        context = getattr(error, "ctx", None)
        where = f" (see `{context.command_path} --help`)" if context is not None else ""
        typer.echo(f"nace: error: {error.format_message()}{where}", err=True)
        sys.exit(error.exit_code)
    except (KeyboardInterrupt, typer.Abort):
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":
    main()
