"""``nace step`` and the live ``nace run`` end to end, on a real pseudo-terminal: keys in,
screens out, the knowledge file written and the terminal restored."""

from __future__ import annotations

import json
import signal
import termios
from contextlib import contextmanager

from typer.testing import CliRunner

from nace_cli.cli import app
from pty_terminal import InPty


@contextmanager
def in_terminal(*args: str, cwd, rows: int = 40, cols: int = 120):
    session = InPty(*args, rows=rows, cols=cols, cwd=cwd)
    try:
        yield session
    finally:
        session.close()


def all_of(*patterns: str) -> str:
    """A pattern the screen matches once every one of ``patterns`` is on it: a frame is
    drawn line by line, and on a slow machine the screen can be caught between its header
    and the rest."""
    return "(?s)" + "".join(f"(?=.*{pattern})" for pattern in patterns)


def test_stepping_food_by_keys(tmp_path):
    with in_terminal("step", "food", "--seed", "1", cwd=tmp_path) as term:
        first = term.wait_for(r"space step")
        assert "step 0" in first and "agent's map" in first and "plan ends in" in first
        after_step = term.press(b" ", all_of(r"step 1 ", "x agent", "new rule"))
        assert "x agent" in after_step and "new rule" in after_step
        manual = term.press(b"d", r"step 2 ")
        assert "step 2 " in manual
        assert term.press(b"i", "imagine which action")
        imagined = term.press(b"\x1b[D", r"imagined ← left: (certainty|no change)")
        assert "step 2 " in imagined  # imagining took no step
        walked = term.press(b"p", r"plan step 1 of \d+")
        assert "step 2 " in walked
        rules = term.press(b"r", all_of(r"rules 1-\d+ of \d+   page 1 of", r"\^right"))
        assert "^right" in rules
        term.press(b"q", "agent's map")
        assert term.press(b"k", "knowledge saved to .nace/food.json")
        assert term.press(b"?", "walk through the current plan")
        term.press(b"x", "space step")
        term.press(b"q", "run summary")
        assert term.exit_code() == 0
        assert termios.tcgetattr(term.slave) == term.settings_before
        summary = term.text().rsplit("run summary", 1)[1]
        assert "MANUAL 1" in summary and "knowledge saved to" in summary
    saved = json.loads((tmp_path / ".nace" / "food.json").read_text())
    assert saved["level"] == "food" and saved["steps"] == 2 and saved["rules"]


def test_ctrl_c_in_step_saves_and_restores_the_terminal(tmp_path):
    with in_terminal("step", "food", "--seed", "2", cwd=tmp_path) as term:
        term.wait_for(r"space step")
        term.press(b" ", r"step 1 ")
        term.press(b"\x03", "run summary")
        assert term.exit_code() == 130
        assert termios.tcgetattr(term.slave) == term.settings_before
    assert (tmp_path / ".nace" / "food.json").exists()


def test_sigterm_in_step_restores_the_terminal(tmp_path):
    with in_terminal("step", "food", "--no-save", cwd=tmp_path) as term:
        term.wait_for(r"space step")
        term.process.send_signal(signal.SIGTERM)
        assert term.exit_code() != 0
        assert termios.tcgetattr(term.slave) == term.settings_before
    assert not (tmp_path / ".nace").exists()


def test_c_runs_until_a_key_and_the_steps_go_on(tmp_path):
    with in_terminal("step", "food", "--seed", "1", "--delay", "0", "--no-save",
                     cwd=tmp_path) as term:
        term.wait_for(r"space step")
        term.press(b"c", r"any key pause")
        term.read_for(0.5)
        paused = term.press(b"x", r"space step")
        steps = int(paused.split("step ", 1)[1].split()[0])
        assert steps > 5
        term.press(b"q", "run summary")
        assert term.exit_code() == 0


def test_the_live_run_ends_with_its_last_frame_and_summary(tmp_path):
    with in_terminal("run", "food", "--seed", "1", "--steps", "30", "--delay", "0",
                     cwd=tmp_path) as term:
        term.wait_for("run summary")
        assert term.exit_code() == 0
        text = term.text()
        last_frame = text.rsplit("step 30 ", 1)
        assert len(last_frame) == 2 and "run summary" in last_frame[1]
    assert (tmp_path / ".nace" / "food.json").exists()


def test_a_live_run_pauses_on_a_key_and_steps_like_nace_step(tmp_path):
    with in_terminal("run", "food", "--seed", "1", "--steps", "1000", "--delay", "0.05",
                     "--no-save", cwd=tmp_path) as term:
        term.wait_for(r"any key pause")
        paused = term.press(b"x", r"space step")
        steps = int(paused.split("step ", 1)[1].split()[0])
        stepped = term.press(b" ", all_of(rf"step {steps + 1} ", "agent's map"))
        assert "agent's map" in stepped
        term.press(b"q", "run summary")
        assert term.exit_code() == 0


def test_a_small_terminal_still_shows_the_header_maps_and_keys(tmp_path):
    with in_terminal("step", "food", "--no-save", rows=16, cols=60, cwd=tmp_path) as term:
        screen = term.wait_for(r"space step")
        lines = [line for line in screen.splitlines() if line.strip()]
        assert lines[0].startswith("food") and "agent's map" in screen
        assert all(len(line.rstrip()) <= 60 for line in screen.splitlines())
        term.press(b"q", "run summary")


def test_step_needs_a_terminal():
    result = CliRunner().invoke(app, ["step", "food"])
    assert result.exit_code == 2
    assert "nace step needs an interactive terminal" in result.output
    assert "Traceback" not in result.output


def test_step_refuses_an_unknown_level_in_one_line():
    result = CliRunner().invoke(app, ["step", "no-such-level"])
    assert result.exit_code == 2
    assert len(result.output.strip().splitlines()) == 1 and "no-such-level" in result.output
