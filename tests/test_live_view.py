"""The live view: frames drawn from fixed snapshots into a recording console, how a frame
fits the terminal, and the keys of a paused view driving a real run."""

from __future__ import annotations

import io
import re

import pytest
from rich.console import Console
from rich.style import Style

from nace_cli.ui import render
from nace_cli.agent.config import AgentConfig
from nace_cli.ui.live import KEY_LIST, MARK_ORDER, RuleLines, Watch
from nace_cli.ui.run_view import (RuleLine, RunSnapshot, keys_screen, live_frame, plain_frame,
                               rules_page, shown_maps)
from nace_cli.runner import AgentRun, prepare, run
from nace_cli.world.level import resolve_level

WORLD = (
    "oooooooo",
    "o x  f o",
    "o   u  o",
    "oooooooo",
)
BELIEF = (
    "oooo....",
    "o x ....",
    "o   u...",
    "oooo....",
)
PREDICTED = (
    "oooo....",
    "o  x....",
    "o   u...",
    "oooo....",
)
LEGEND = {"o": "wall", "x": "agent", "f": "food", "u": "cup", " ": "free"}
RULE = "<(v=[], c[ 0, 0]='x', c[ 1, 0]=' ', ^right) => (v=[], c[ 0, 0]=' ', R(r)=0)>"
OTHER = "<(v=[], c[-1, 0]='x', c[ 0, 0]=' ', ^right) => (v=[], c[ 0, 0]='x', R(r)=0)>"


def snapshot(**changes) -> RunSnapshot:
    fields = dict(
        level="food", step=12, score=3, value_names=("score", "egg"), values=(3, 1),
        behaviour="ACHIEVE", plan=("right", "right", "down"), rules=42,
        steps_per_second=150.0, world=WORLD, belief=BELIEF, predicted=PREDICTED,
        legend=LEGEND, episode=1, certainty=0.75, window=(0, 0, 3, 3),
        rule_lines=(RuleLine(RULE, 1.0, 0.9, "new"), RuleLine(OTHER, 0.5, 0.67, "contradicted")),
        log=("step 11: reward +1", "step 12: new rule " + RULE),
        bindings=(("space", "step"), ("q", "quit")))
    fields.update(changes)
    return RunSnapshot(**fields)


def draw(renderable, width: int = 120) -> str:
    console = Console(record=True, width=width, color_system="truecolor", force_terminal=True,
                      file=io.StringIO())
    console.print(renderable)
    return console.export_text()


def maps_block(text: str, height: int = len(WORLD)) -> list[str]:
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("world"))
    return lines[start + 1:start + 1 + height]


def map_columns(text: str, height: int = len(WORLD)) -> list[list[str]]:
    """The maps of a frame, each as its rows, cut where the titles above them start."""
    title = next(line for line in text.splitlines() if line.startswith("world"))
    starts = [0] + [title.index(name) for name in ("agent's map", "plan ", "imagined ")
                    if name in title]
    rows = maps_block(text, height)
    bounds = list(zip(starts, starts[1:] + [None]))
    return [[row[a:b].rstrip() for row in rows] for a, b in bounds]


# --- the frame's content ---------------------------------------------------------------------


def test_the_header_shows_every_field():
    text = draw(live_frame(snapshot()))
    first, second = text.splitlines()[:2]
    for field in ("food", "step 12", "score 3", "egg 1", "ACHIEVE", "certainty 0.75",
                  "rules 42", "150 steps/s"):
        assert field in first, field
    assert "plan →→↓" in second and "(3 steps)" in second
    assert "timesteps" not in first  # as many as steps: not worth a word
    turned = draw(live_frame(snapshot(timesteps=31))).splitlines()[0]
    assert "step 12 (31 timesteps)" in turned
    labelled = snapshot(value_names=("score", "carrying"), value_labels={("carrying", 1): "a key"})
    assert "carrying a key" in draw(live_frame(labelled)).splitlines()[0]
    assert "carrying a key" in plain_frame(labelled).splitlines()[0]


def test_the_three_maps_stand_side_by_side_glyph_for_glyph():
    text = draw(live_frame(snapshot()))
    title = next(line for line in text.splitlines() if line.startswith("world"))
    assert "agent's map" in title and "plan ends in" in title
    world, belief, predicted = map_columns(text)
    assert world == list(WORLD)
    assert belief == [row.replace(".", render.UNKNOWN_CELL) for row in BELIEF]
    assert predicted == [row.replace(".", render.UNKNOWN_CELL) for row in PREDICTED]


def test_the_agents_map_lights_its_view_dims_the_rest_and_marks_the_unknown():
    text = render.belief_text(BELIEF, LEGEND, (0, 0, 3, 3))
    console = Console()
    row = len(BELIEF[0]) + 1
    in_view = text.get_style_at_offset(console, row + 1)       # (1, 1): free, in view
    remembered = text.get_style_at_offset(console, 3 * row)    # (3, 0): wall, out of view
    unknown = text.get_style_at_offset(console, 5)             # (0, 5): never seen
    assert in_view.bgcolor == Style.parse(f"on {render.VIEW_BACKGROUND}").bgcolor
    assert remembered.dim and not in_view.dim
    assert unknown == Style.parse(render.UNKNOWN_STYLE)
    assert text.plain.splitlines()[0] == "oooo····"


def test_a_predicted_map_is_not_dimmed():
    text = render.belief_text(PREDICTED, LEGEND, None)
    assert not any(span.style and Style.parse(str(span.style)).dim for span in text.spans)


def test_the_legend_names_only_the_glyphs_present():
    text = draw(live_frame(snapshot(world=WORLD[:1] + ("o x    o",) + WORLD[2:])))
    legend = next(line for line in text.splitlines() if "agent" in line and "wall" in line)
    assert "x agent" in legend and "u cup" in legend and "· unknown" in legend
    assert "food" not in legend


def test_the_rules_panel_lists_rules_in_notation_with_truth_values_and_marks():
    text = draw(live_frame(snapshot()), width=160)
    assert f"+ {RULE} (1.00, 0.90)" in text
    assert f"✗ {OTHER} (0.50, 0.67)" in text
    assert "2 of 42" in text


def test_rules_changed_in_the_last_step_are_highlighted():
    console = Console(record=True, width=160, color_system="truecolor", force_terminal=True)
    console.print(live_frame(snapshot(rule_lines=(RuleLine(RULE, 1.0, 0.9, "new"),
                                                  RuleLine(OTHER, 1.0, 0.9, "")))))
    html = console.export_text(styles=True)
    new_line = next(line for line in html.splitlines() if RULE in line)
    plain_line = next(line for line in html.splitlines() if OTHER in line)
    assert "\x1b[1;32m" in new_line and "\x1b[1;32m" not in plain_line


def test_the_event_log_shows_the_latest_lines():
    log = tuple(f"step {n}: reward +1" for n in range(1, 21))
    text = draw(live_frame(snapshot(log=log), height=60))
    assert "step 20: reward +1" in text and "step 16: reward +1" in text
    assert "step 15: reward +1" not in text


def test_the_help_line_and_message_are_at_the_bottom():
    lines = draw(live_frame(snapshot(message="knowledge saved to x.json"))).splitlines()
    assert lines[-2] == "knowledge saved to x.json"
    assert lines[-1].startswith("space step") and "q quit" in lines[-1]


# --- fitting the terminal --------------------------------------------------------------------


def large(**changes) -> RunSnapshot:
    rows = tuple("o" + " " * 38 + "o" for _ in range(20))
    return snapshot(world=rows, belief=rows, predicted=rows, window=(5, 5, 5, 5), **changes)


def test_a_40_by_20_map_fits_a_120_column_terminal():
    text = draw(live_frame(large(), 120, 40), width=120)
    assert max(len(line) for line in text.splitlines()) <= 120
    title = next(line for line in text.splitlines() if line.startswith("world"))
    assert "agent's map" in title  # the plan's end is the map that makes room
    assert "plan ends in" not in title
    assert all(len(line.rstrip()) in (40, 83) for line in maps_block(text))


def test_narrower_terminals_drop_the_world_before_the_agents_map():
    assert shown_maps(large(), 200) == ["world", "belief", "predicted"]
    assert shown_maps(large(), 100) == ["world", "belief"]
    assert shown_maps(large(), 60) == ["belief"]


@pytest.mark.parametrize("height", [14, 18, 24, 40])
def test_a_short_terminal_drops_panels_instead_of_overflowing(height):
    frame = snapshot(rule_lines=tuple(RuleLine(RULE, 1.0, 0.5) for _ in range(50)))
    lines = draw(live_frame(frame, 120, height)).splitlines()
    assert len(lines) <= height
    assert lines[0].startswith("food") and lines[-1].startswith("space step")
    assert any(line.startswith("world") for line in lines)


def test_the_rules_go_before_the_log_when_height_is_short():
    frame = snapshot(rule_lines=tuple(RuleLine(RULE, 1.0, 0.5) for _ in range(50)))
    text = draw(live_frame(frame, 120, 12))
    assert "changed in the last step first" not in text and "step 12: new rule" in text


def test_the_rules_pages():
    lines = tuple(RuleLine(f"rule {n}", 1.0, 0.5) for n in range(1, 26))
    first = draw(rules_page(lines, 0, 10))
    assert "rules 1-10 of 25   page 1 of 3" in first and "rule 10 " in first
    assert "rule 11 " not in first
    last = draw(rules_page(lines, 7, 10))  # past the end: the last page
    assert "rules 21-25 of 25   page 3 of 3" in last and "rule 25 " in last


def test_the_key_list_names_every_key():
    text = draw(keys_screen(KEY_LIST))
    for keys in ("space, enter", "w a s d", "i, then a direction", "p", "r", "c", "k", "?",
                 "q, Ctrl-C"):
        assert keys in text


def test_the_plain_frame_has_no_escape_codes_and_the_maps_side_by_side():
    text = plain_frame(snapshot(events=("food taken",)))
    assert "\x1b" not in text
    lines = text.splitlines()
    assert "score 3" in lines[0] and "ACHIEVE" in lines[0]
    assert lines[2] == f"{WORLD[0]}   {BELIEF[0]:<11}   {PREDICTED[0]}"
    assert lines[-1] == "events: food taken"


# --- keys driving a real run -----------------------------------------------------------------


def food_run(seed: int = 1) -> AgentRun:
    env, agent = prepare(resolve_level("food"), AgentConfig(), seed)
    return AgentRun(env, agent, seed)


def watch_of(stepper: AgentRun, height: int = 40, **options) -> tuple[Watch, Console]:
    console = Console(record=True, width=120, height=height, force_terminal=True,
                      file=io.StringIO())
    return Watch(stepper, console, keys=0, paused=True, **options), console


def screen(watch: Watch) -> str:
    return draw(watch.frame())


def unattended(steps: int, seed: int = 1) -> list[str]:
    env, agent = prepare(resolve_level("food"), AgentConfig(), seed)
    taken: list[str] = []
    run(env, agent, steps, seed, lambda report: taken.append(report.decision.action))
    return taken


def test_stepping_by_hand_and_looking_inside_is_the_same_run_as_unattended():
    stepper = food_run()
    watch, _ = watch_of(stepper)
    taken = []
    for number in range(40):
        if number % 5 == 0:  # look into the agent's mind first: it must change nothing
            for key in ("i", "left", "p", "p", "r", "space", "q", "?", "x", "escape"):
                watch.press(key)
            screen(watch)
        watch.press("space")
        taken.append(stepper.last.decision.action)
    assert taken == unattended(40)


def test_an_action_taken_for_the_agent_is_learned_from():
    stepper = food_run()
    watch, _ = watch_of(stepper)
    watch.press("d")
    report = stepper.last
    assert report.decision.action == "right" and report.decision.behaviour == "MANUAL"
    assert stepper.result.behaviours["MANUAL"] == 1
    learned = [rule for rule in stepper.agent.knowledge.rules if rule.action == "right"]
    assert learned, "no rule of the action taken by hand"


def test_imagining_shows_the_predicted_state_of_that_action():
    stepper = food_run()
    watch, _ = watch_of(stepper)
    for _ in range(30):
        watch.press("space")
    watch.press("i")
    assert "imagine which action" in screen(watch)
    watch.press("left")
    shown = screen(watch)
    assert "imagined ← left" in shown
    predicted = stepper.agent.imagine("left")
    expected = stepper.agent.rows_of(predicted)
    imagined = map_columns(shown, len(expected))[2]
    assert imagined == [row.replace(".", render.UNKNOWN_CELL).rstrip() for row in expected]


def test_p_walks_through_the_plan_and_back_to_its_end():
    stepper = food_run()
    watch, _ = watch_of(stepper)
    while len(stepper.next_decision().plan) < 3:
        watch.press("space")
    plan = stepper.next_decision().plan
    watch.press("p")
    assert f"plan step 1 of {len(plan)}" in screen(watch)
    for _ in range(len(plan) - 1):
        watch.press("p")
    assert f"plan step {len(plan)} of {len(plan)}" in screen(watch)
    walked = stepper.agent.imagine_plan(plan)[-1]
    assert walked.cells == stepper.next_decision().final.cells
    watch.press("p")
    assert "plan ends in" in screen(watch) and "back at the end of the plan" in screen(watch)


def test_r_pages_the_rules_and_goes_back():
    stepper = food_run()
    watch, _ = watch_of(stepper, height=12)
    for _ in range(20):
        watch.press("space")
    watch.press("r")
    first = screen(watch)
    total = len(stepper.agent.knowledge.rules)
    assert re.search(rf"rules 1-\d+ of {total}", first)
    watch.press("space")
    assert "page 2 of" in screen(watch)
    watch.press("q")
    assert "agent's map" in screen(watch) and not watch.quitting


def test_k_saves_and_says_where():
    saved = []
    stepper = food_run()
    watch, _ = watch_of(stepper, save=lambda: saved.append(1) or "here.json")
    watch.press("k")
    assert saved == [1] and "knowledge saved to here.json" in screen(watch)
    unsaved, _ = watch_of(food_run())
    unsaved.press("k")
    assert "saving is off" in screen(unsaved)


def test_keys_with_no_meaning_say_so_and_q_quits():
    watch, _ = watch_of(food_run())
    watch.press("z")
    assert "'z' does nothing here; ? lists the keys" in screen(watch)
    watch.press("?")
    assert "the full list of rules" in screen(watch)
    watch.press("x")
    watch.press("q")
    assert watch.quitting


def test_the_run_log_tells_new_rules_rewards_and_events():
    stepper = food_run()
    while stepper.score < 2:
        stepper.step()
    log = "\n".join(stepper.log)
    assert "step 1: new rule <(" in log
    assert re.search(r"step \d+: reward \+1\nstep \d+: food taken", log)


def test_the_rule_lines_put_what_changed_first_and_make_each_notation_once():
    stepper = food_run()
    for _ in range(15):
        stepper.step()
    lines = RuleLines()
    shown = lines.lines(stepper.agent.knowledge, 10)
    marks = [line.mark for line in shown]
    assert marks == sorted(marks, key=MARK_ORDER.index)
    changed = stepper.agent.knowledge.last_step.changed
    assert sum(1 for line in shown if line.mark) == min(len(changed), 10)
    texts = dict(lines.texts)
    lines.lines(stepper.agent.knowledge, 10)
    assert all(lines.texts[rule] is texts[rule] for rule in texts)
