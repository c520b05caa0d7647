"""Level generators: the same arguments give the same bytes, the counts asked for are there,
every map can be solved, and impossible parameters are one line and exit code 2."""

from __future__ import annotations

from collections import deque

import pytest

from cli_errors import assert_one_line_error
from nace_cli.errors import LevelError
from nace_cli.study.reference import run_reference
from nace_cli.world.generate import KINDS, generate
from nace_cli.world.level import parse_level
from nace_cli.world.simulator import GridWorld


def glyph_count(text: str, glyph: str) -> int:
    return text.split("map:\n", 1)[1].count(glyph)


def test_the_same_arguments_give_the_same_bytes_and_another_seed_another_map():
    for kind in KINDS:
        first = generate(kind, 16, 9, seed=4)
        assert generate(kind, 16, 9, seed=4) == first
        assert generate(kind, 16, 9, seed=5) != first
        level = parse_level(first)
        assert (level.width, level.height) == (16, 9)


@pytest.mark.parametrize("kind", list(KINDS))
def test_every_kind_is_solved_by_the_reference_within_300_steps(kind):
    for seed in (1, 2, 3):
        world = GridWorld(parse_level(generate(kind, 12, 7, seed)))
        result = run_reference(world, 300, seed=1)
        assert result.score + result.objectives >= 1, (kind, seed)


def test_larger_maps_of_the_pushing_kinds_are_solved_too():
    for kind in ("soccer", "sokoban", "keys-and-doors"):
        world = GridWorld(parse_level(generate(kind, 24, 12, 2)))
        result = run_reference(world, 150, seed=1)
        assert result.score >= 1, kind


def test_the_counts_asked_for_are_on_the_map():
    assert glyph_count(generate("soccer", 24, 12, 1, balls=3), "0") == 3
    text = generate("keys-and-doors", 20, 9, 1, keys=1, doors=3, batteries=5)
    assert (glyph_count(text, "k"), glyph_count(text, "D"), glyph_count(text, "b")) == (1, 3, 5)
    assert glyph_count(generate("food-with-cat", 20, 10, 1, cats=2), "v") \
        + glyph_count(generate("food-with-cat", 20, 10, 1, cats=2), "^") == 2
    text = generate("sokoban", 20, 10, 1, boxes=3)
    assert glyph_count(text, "#") == 3 and glyph_count(text, "=") == 3
    assert glyph_count(generate("egg-delivery", 20, 10, 1, eggs=5), "O") == 5
    assert glyph_count(generate("food", 12, 7, 1, walls=0), "o") == 2 * 12 + 2 * 5


def test_a_kind_keeps_its_settings_and_the_file_records_its_command():
    pong = parse_level(generate("pong", 14, 8, 1))
    assert pong.actions == ("up", "down", "stay") and not pong.symmetric
    assert pong.view == (4, 3)
    text = generate("cup-on-table", 12, 7, 1)
    assert parse_level(text).objective is not None
    assert "# nace generate cup-on-table --width 12 --height 7 --seed 1\n" in text
    sokoban = parse_level(generate("sokoban", 12, 7, 1))
    assert sokoban.ends_when_gone == "box" and sokoban.episode_length == 300


def test_fences_are_shortcuts_never_the_only_way():
    for seed in range(1, 6):
        level = parse_level(generate("electric-fences", 20, 10, seed))
        rows = level.rows
        open_cells = {(r, c) for r, row in enumerate(rows) for c, g in enumerate(row)
                      if g not in "oz"}
        start = next(iter(open_cells))
        seen, queue = {start}, deque([start])
        while queue:
            r, c = queue.popleft()
            for nxt in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
                if nxt in open_cells and nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
        assert seen == open_cells, seed


@pytest.mark.parametrize("call, words", [
    (lambda: generate("maze"), ("no level kind 'maze'", "soccer")),
    (lambda: generate("soccer", boxes=2), ("soccer levels take no boxes",)),
    (lambda: generate("soccer", 4, 4), ("soccer levels are 7 to",)),
    (lambda: generate("keys-and-doors", 12, 7, keys=0), ("at least one of keys",)),
    (lambda: generate("keys-and-doors", 12, 7, doors=4), ("4 doors need a height",)),
    (lambda: generate("sokoban", 12, 7, boxes=40), ("do not fit",)),
])
def test_impossible_parameters_are_a_level_error(call, words):
    with pytest.raises(LevelError) as raised:
        call()
    for word in words:
        assert word in str(raised.value)


def test_the_command_writes_the_file_and_keeps_an_existing_one(nace, tmp_path):
    out = tmp_path / "made" / "soccer.level"
    result = nace("generate", "soccer", "--width", "20", "--height", "9", "--seed", "3",
                  "--out", out)
    assert result.exit_code == 0, result.output
    assert out.read_text() == generate("soccer", 20, 9, 3)
    out.write_text("mine")
    assert_one_line_error(nace("generate", "soccer", "--out", out), "exists", "--force")
    assert out.read_text() == "mine"
    assert nace("generate", "soccer", "--out", out, "--force").exit_code == 0
    assert out.read_text() == generate("soccer")
    printed = nace("generate", "pong", "--seed", "2")
    assert printed.stdout == generate("pong", seed=2)


def test_the_command_reports_impossible_parameters_in_one_line(nace):
    assert_one_line_error(nace("generate", "sokoban", "--balls", "2"), "take no balls")
    assert_one_line_error(nace("generate", "sokoban", "--width", "3"), "7 to 120 wide")
