"""The Rich renderables of the world: drawn on fixed data into a recording console."""

from __future__ import annotations

from rich.console import Console, Group
from rich.style import Style

from nace_cli.ui import render
from nace_cli.world.objects import DEFAULT_LEGEND, OBJECT_TYPES

MAP = (
    "oooooooo",
    "o x  f o",
    "o   u  o",
    "oooooooo",
)
LEGEND = {"o": "wall", "x": "agent", "f": "food", "u": "cup", " ": "free"}


def draw(renderable, width: int = 100) -> str:
    console = Console(record=True, width=width, color_system="truecolor", force_terminal=True)
    console.print(renderable)
    return console.export_text()


def style_at(text, offset: int) -> Style:
    return text.get_style_at_offset(Console(), offset)


def test_every_object_type_has_its_own_fixed_colour():
    for kind in OBJECT_TYPES:
        assert kind.name in render.OBJECT_STYLES, kind.name
    drawn = {name: style for name, style in render.OBJECT_STYLES.items() if name != "free"}
    # Only the two headings of the one cat share a colour.
    assert len(set(drawn.values())) == len(drawn) - 1


def test_the_map_is_drawn_glyph_for_glyph():
    assert draw(render.map_text(MAP, LEGEND)).splitlines() == list(MAP)


def test_each_cell_is_coloured_by_its_object_type():
    text = render.map_text(MAP, LEGEND)
    width = len(MAP[0]) + 1  # and the newline
    assert style_at(text, 0) == Style.parse(render.OBJECT_STYLES["wall"])
    assert style_at(text, width + 2) == Style.parse(render.OBJECT_STYLES["agent"])
    assert style_at(text, width + 5) == Style.parse(render.OBJECT_STYLES["food"])
    assert style_at(text, 2 * width + 4) == Style.parse(render.OBJECT_STYLES["cup"])


def test_glyphs_outside_the_legend_are_drawn_dim():
    text = render.map_text(("o.", ".x"), {"o": "wall", "x": "agent"})
    assert draw(text).splitlines() == ["o.", ".x"]
    assert style_at(text, 1) == Style.parse(render.UNKNOWN_STYLE)


def test_a_map_wider_than_the_screen_is_cut_not_wrapped():
    rows = ("o" * 60, "o" + " " * 58 + "o")
    # Inside a Group, as on the play screen: Console.print merges bare Texts, losing no_wrap.
    lines = draw(Group(render.map_text(rows, DEFAULT_LEGEND)), width=20).splitlines()
    assert lines == ["o" * 20, "o" + " " * 19]


def test_values_line_names_step_score_and_inventory():
    line = draw(render.values_text(("score", "key", "egg"), (3, 1, 0), steps=7)).strip()
    assert line == "step 7   score 3   key 1   egg 0"


def test_values_line_shows_episode_length_and_last_reward():
    line = draw(render.values_text(("score",), (2,), steps=5, episode_length=40, reward=1))
    assert line.strip() == "step 5 of 40   score 2 (+1)"
    line = draw(render.values_text(("score",), (-1,), steps=1, reward=-1))
    assert line.strip() == "step 1   score -1 (-1)"


def test_legend_lists_glyph_name_and_note():
    table = render.legend_table((("x", "agent", "you"), ("f", "food", "eaten for +1")))
    lines = [line.rstrip() for line in draw(table).splitlines()]
    assert lines == ["x agent you", "f food  eaten for +1"]


def test_events_oldest_first_or_a_note_when_none():
    assert draw(render.events_text(["step 1: food taken", "step 4: goal"])).splitlines() == [
        "step 1: food taken", "step 4: goal"]
    assert draw(render.events_text([])).strip() == "nothing has happened yet"


def test_keys_line():
    line = draw(render.keys_text((("← a", "move"), ("q", "quit")))).strip()
    assert line == "← a move  ·  q quit"


VIEW = render.PlayView(
    title="food  episode 1", subtitle="Collect food.", rows=MAP, legend=LEGEND,
    value_names=("score", "key"), values=(3, 1), steps=12, reward=1,
    key_entries=(("x", "agent", "you"), ("f", "food", "eaten for +1")),
    events=("step 12: food taken",), message="'z' does nothing here.",
    bindings=(("↑ w", "move"), ("q", "quit")))


def test_play_screen_puts_map_and_values_side_by_side_when_wide():
    lines = draw(render.play_screen(VIEW), width=100).splitlines()
    assert lines[0].startswith("food  episode 1  Collect food.")
    for row in MAP:
        assert any(f"│ {row} │" in line for line in lines), row
    assert "step 12   score 3 (+1)   key 1" in lines[1]  # beside the top of the map
    screen = "\n".join(lines)
    for shown in ("x agent you", "f food  eaten for +1", "step 12: food taken",
                  "'z' does nothing here.", "↑ w move  ·  q quit"):
        assert shown in screen


def test_play_screen_stacks_on_a_narrow_screen_and_keeps_the_map_whole():
    lines = draw(render.play_screen(VIEW), width=34).splitlines()
    map_lines = [line for line in lines if line.startswith("│ ")]
    assert [line[2:2 + len(MAP[0])] for line in map_lines] == list(MAP)
    below = lines.index(next(line for line in lines if line.startswith("╰"))) + 1
    assert lines[below].strip() == "step 12   score 3 (+1)   key 1"


def test_a_plan_shows_each_action_done_facing_a_way_by_its_verb_and_arrow():
    from nace_cli.ui.run_view import plan_arrows
    assert plan_arrows(["left", "drop-up", "pickup-right", "stay", "jump"]) == "←d↑p→·j"
    assert plan_arrows(["up"] * 3, most=2) == "↑↑…"
