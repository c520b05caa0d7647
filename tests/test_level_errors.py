"""Broken level files, given to the real `nace play` command: one line naming the place, exit 2."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from nace_cli.cli import app
from nace_cli.world import GridWorld, load_level

runner = CliRunner()

GOOD_HEADER = "name: broken\n"
ROOM = "oooo\nox o\noooo\n"


def play_file(level: Path | str):
    """Run `nace play LEVEL`; return the result and the text it printed (stderr or mixed)."""
    result = runner.invoke(app, ["play", str(level)])
    try:
        printed = result.stderr  # Click 8.2+ and Typer's own runner keep stderr apart
    except ValueError:  # older Click with mix_stderr=True: stderr is in the output
        printed = ""
    return result, printed or result.output


def assert_one_line_error(path: Path, where: str = "", fragment: str = "") -> str:
    result, printed = play_file(path)
    assert result.exit_code == 2, printed
    assert "Traceback" not in printed and "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    lines = printed.strip().splitlines()
    assert len(lines) == 1, printed
    line = lines[0]
    assert line.startswith(f"nace: error: {path}{where}: "), line
    assert fragment in line, line
    return line


def write(tmp_path: Path, text: str | bytes, name: str = "broken.level") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def test_missing_file(tmp_path):
    assert_one_line_error(tmp_path / "nowhere.level", fragment="no such file")


def test_directory(tmp_path):
    folder = tmp_path / "levels.level"
    folder.mkdir()
    assert_one_line_error(folder, fragment="directory")


def test_empty_file(tmp_path):
    assert_one_line_error(write(tmp_path, ""), fragment="empty")
    assert_one_line_error(write(tmp_path, "\n  \n\t\n"), fragment="empty")


def test_binary_file(tmp_path):
    assert_one_line_error(write(tmp_path, b"map:\nox\x00\x01\x02o\n"), fragment="binary")


def test_file_that_is_not_utf8(tmp_path):
    path = write(tmp_path, GOOD_HEADER.encode() + b"description: caf\xe9\nmap:\nox\n")
    assert_one_line_error(path, where=":2", fragment="UTF-8")


def test_no_agent(tmp_path):
    assert_one_line_error(write(tmp_path, GOOD_HEADER + "map:\noooo\no  o\noooo\n"),
                          where=":3", fragment="no agent")


@pytest.mark.parametrize("entry", ["x = wall", "_ = trash", "* = wall"])
def test_legend_glyph_that_already_stands_for_another_type(tmp_path, entry):
    # Otherwise the displaced type (the agent; the nest an egg leaves; a placed box) could
    # not be drawn at all.
    path = write(tmp_path, GOOD_HEADER + f"legend: {entry}\nmap:\noooo\nox o\noooo\n")
    assert_one_line_error(path, where=":2:8", fragment="already stands for")


def test_legend_gives_new_glyphs(tmp_path):
    # '!' frees '_', then '_' frees 't', then 't' takes the nest: two glyphs swapped.
    path = write(tmp_path, "legend: w = wall\nlegend: ! = nest\nlegend: _ = trash\n"
                           "legend: t = nest\nmap:\nwwwww\nwx_Ow\nwwwww\n")
    level = load_level(path)
    assert [level.glyph_of(name) for name in ("wall", "trash", "nest")] == ["w", "_", "t"]
    assert "o" not in dict(level.legend) and "!" not in dict(level.legend)
    world = GridWorld(level)
    world.reset(0)
    world.step("right")
    world.step("right")
    assert world.render_rows() == ["wwwww", "w xtw", "wwwww"]
    assert_one_line_error(write(tmp_path, "legend: w = wall\nmap:\nooo\nox\n"), where=":3:1",
                          fragment="unknown glyph 'o'")


def test_two_agents_name_the_second(tmp_path):
    path = write(tmp_path, GOOD_HEADER + "map:\noooooo\nox  xo\noooooo\n")
    line = assert_one_line_error(path, where=":4:5", fragment="second agent")
    assert "line 4, column 2" in line


def test_unknown_glyph_names_line_and_column(tmp_path):
    path = write(tmp_path, GOOD_HEADER + "# a comment\n\nmap:\n\noooooo\nox   o\noo o?o\n")
    assert_one_line_error(path, where=":8:5", fragment="unknown glyph '?'")


def test_reserved_unknown_glyph_in_the_map(tmp_path):
    path = write(tmp_path, GOOD_HEADER + "map:\nox.o\n")
    assert_one_line_error(path, where=":3:3", fragment="unknown glyph '.'")


@pytest.mark.parametrize("header, fragment", [
    ("view: x", "view"),
    ("view: 3", "view"),
    ("view: 40 2", "at most 30"),
    ("actions: left jump", "actions"),
    ("symmetric: maybe", "yes or no"),
    ("episode-length: 0", "episode-length"),
    ("slippery: 1.5", "probability"),
    ("objective: cup near table", "objective"),
    ("ends-when-gone: dragon", "unknown object type 'dragon'"),
    ("legend: ab = wall", "legend"),
    ("legend: . = wall", "reserved"),
    ("legend: w = dragon", "unknown object type 'dragon'"),
    ("name: one\nname: two", "twice"),
])
def test_bad_header_value(tmp_path, header, fragment):
    path = write(tmp_path, f"# header\n{header}\nmap:\n{ROOM}")
    line_number = 2 + header.count("\n")
    column = len("legend: ") if header.startswith("legend") else 1
    assert_one_line_error(path, where=f":{line_number}:{column}", fragment=fragment)


def test_unknown_header_key(tmp_path):
    path = write(tmp_path, GOOD_HEADER + "colour: blue\nmap:\n" + ROOM)
    assert_one_line_error(path, where=":2:1", fragment="unknown header key 'colour'")


def test_line_that_is_neither_header_nor_map(tmp_path):
    path = write(tmp_path, GOOD_HEADER + "oooo\nox o\n")
    assert_one_line_error(path, where=":2:1", fragment="key: value")


def test_no_map_line(tmp_path):
    assert_one_line_error(write(tmp_path, GOOD_HEADER + "view: 2 2\n"), fragment="map:")


def test_empty_map(tmp_path):
    assert_one_line_error(write(tmp_path, GOOD_HEADER + "map:\n\n   \n"), where=":2",
                          fragment="empty")


def test_absurdly_large_map_is_refused_quickly(tmp_path):
    rows = ["x" + "o" * 999] + ["o" * 1000] * 999
    path = write(tmp_path, GOOD_HEADER + "map:\n" + "\n".join(rows) + "\n")
    started = time.perf_counter()
    assert_one_line_error(path)
    assert time.perf_counter() - started < 2.0


@pytest.mark.parametrize("width, height", [(121, 3), (3, 61)])
def test_map_just_over_the_size_limit_is_refused(tmp_path, width, height):
    rows = ["x" + "o" * (width - 1)] + ["o" * width] * (height - 1)
    path = write(tmp_path, GOOD_HEADER + "map:\n" + "\n".join(rows) + "\n")
    assert_one_line_error(path, where=":3", fragment="at most 120 x 60")


def test_unknown_shipped_level_name():
    result, printed = play_file("no-such-level")
    assert result.exit_code == 2
    assert len(printed.strip().splitlines()) == 1
    assert "'no-such-level'" in printed and "sokoban" in printed and "Traceback" not in printed


def test_one_cell_map_holding_only_the_agent_works(tmp_path):
    level = load_level(write(tmp_path, "map:\nx\n", name="cell.level"))
    assert (level.name, level.rows) == ("cell", ("x",))
    world = GridWorld(level)
    observation = world.reset(0)
    assert observation.window == ("x",) and observation.origin == (0, 0)
    for action in world.spec.actions:
        observation = world.step(action)
        assert observation.agent == (0, 0) and observation.values == (0,)
    assert world.render_rows() == ["x"]
