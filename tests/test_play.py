"""``nace play``: key names from a pseudo-terminal, the play loop, and the command end to end."""

from __future__ import annotations

import io
import os
import signal
import termios
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
from typer.testing import CliRunner

from nace_cli.ui import terminal
from nace_cli.cli import app
from nace_cli.errors import NaceError
from nace_cli.ui.play import PlaySession
from nace_cli.world.level import parse_level, resolve_level
from pty_terminal import InPty

ROOT = Path(__file__).resolve().parents[1]


# --- terminal: key-at-a-time mode and key names ----------------------------------------------


@contextmanager
def pty_pair():
    """A pseudo-terminal: the master fd (the keyboard and screen side) and the slave as a
    text stream (what a program's stdin would be)."""
    master, slave = os.openpty()
    stream = os.fdopen(slave, "r", closefd=False)
    try:
        yield master, stream
    finally:
        stream.close()
        os.close(slave)
        os.close(master)


def test_raw_keys_switches_off_line_mode_echo_and_signals_then_restores():
    with pty_pair() as (master, stream):
        before = termios.tcgetattr(stream.fileno())
        with terminal.raw_keys(stream) as fd:
            inside = termios.tcgetattr(fd)
            for flag in (termios.ICANON, termios.ECHO, termios.ISIG):
                assert not inside[3] & flag
        assert termios.tcgetattr(stream.fileno()) == before


@pytest.mark.parametrize("error", [KeyboardInterrupt, RuntimeError, SystemExit])
def test_raw_keys_restores_the_terminal_when_interrupted(error):
    with pty_pair() as (master, stream):
        before = termios.tcgetattr(stream.fileno())
        with pytest.raises(error):
            with terminal.raw_keys(stream):
                raise error()
        assert termios.tcgetattr(stream.fileno()) == before


def test_raw_keys_refuses_what_is_not_a_terminal():
    with pytest.raises(NaceError, match="^nace play needs an interactive terminal$"):
        with terminal.raw_keys(io.StringIO()):
            pass
    read_end, write_end = os.pipe()
    with os.fdopen(read_end) as pipe, pytest.raises(NaceError):
        with terminal.raw_keys(pipe):
            pass
    os.close(write_end)


@pytest.mark.parametrize("typed, keys", [
    (b"\x1b[A\x1b[B\x1b[C\x1b[D", ["up", "down", "right", "left"]),
    (b"\x1bOA\x1bOB\x1bOC\x1bOD", ["up", "down", "right", "left"]),
    (b"\x1b[1;5A\x1b[3~\x1b[H", ["up", "delete", "home"]),
    (b"wasd", ["w", "a", "s", "d"]),
    (b" \r\n\t\x7f", ["space", "enter", "enter", "tab", "backspace"]),
    (b"\x03\x04\x1a", ["ctrl-c", "ctrl-d", "ctrl-z"]),
    ("é€Q".encode(), ["é", "€", "Q"]),
    (b"\x1bx\x1b[Zq", ["alt-x", "unknown", "q"]),
])
def test_read_key_names_keys_and_escape_sequences(typed, keys):
    with pty_pair() as (master, stream), terminal.raw_keys(stream) as fd:
        os.write(master, typed)
        assert [terminal.read_key(fd, timeout=1.0) for _ in keys] == keys
        assert terminal.read_key(fd, timeout=0) is None


def test_a_lone_escape_is_a_key_and_does_not_wait_for_more():
    with pty_pair() as (master, stream), terminal.raw_keys(stream) as fd:
        os.write(master, b"\x1b")
        started = time.monotonic()
        assert terminal.read_key(fd, timeout=1.0) == "escape"
        assert time.monotonic() - started < 0.5
        os.write(master, b"q")
        assert terminal.read_key(fd, timeout=1.0) == "q"


def test_read_key_times_out_with_none():
    with pty_pair() as (master, stream), terminal.raw_keys(stream) as fd:
        assert terminal.read_key(fd, timeout=0.05) is None


# --- the play loop, without a terminal --------------------------------------------------------


def food_session() -> PlaySession:
    return PlaySession(resolve_level("food"), seed=1)


def test_wasd_and_arrows_move_the_agent():
    session = food_session()
    start = session.world.board.agent
    assert session.press("d") and session.world.board.agent == (start[0], start[1] + 1)
    assert session.press("up") and session.world.board.agent == (start[0] - 1, start[1] + 1)
    assert session.press("A") and session.world.board.agent == (start[0] - 1, start[1])
    assert session.world.steps == 3 and session.message == ""


def test_keys_without_an_action_here_step_nothing_and_give_a_hint():
    session = food_session()
    session.press("space")  # food has no 'stay'
    assert session.world.steps == 0
    assert "does not allow waiting" in session.message
    session.press("x")
    assert session.world.steps == 0
    assert session.message.startswith("'x' does nothing here. Keys: up, down, left, right")


def test_space_waits_where_the_level_allows_it():
    session = PlaySession(resolve_level("pong"), seed=0)
    assert session.press("space") and session.world.steps == 1
    session.press("left")
    assert session.world.steps == 1 and "does not allow moving left" in session.message
    assert ("space", "wait") in session.bindings()


def test_eating_food_scores_and_is_logged():
    session = food_session()
    for key in "dwwdddddw":
        session.press(key)
    view = session.view()
    assert view.values == (1,) and view.reward == 1 and view.steps == 9
    assert view.events == ("step 9: food taken",)
    assert session.summary() == "food: 9 steps, score 1"


def test_quit_keys_end_the_loop():
    for key in ("q", "Q", "ctrl-c", "ctrl-d"):
        assert food_session().press(key) is False


SHORT = """\
name: short
episode-length: 2
map:
ooooo
ox  o
ooooo
"""


def test_the_end_of_an_episode_is_told_and_r_starts_another():
    session = PlaySession(parse_level(SHORT), seed=0)
    session.press("d")
    session.press("d")
    assert session.observation.episode_end
    assert session.message.startswith("Episode over (out of steps), score 0.")
    session.press("a")
    assert session.world.steps == 2 and "r plays a new one" in session.message
    session.press("r")
    assert session.world.steps == 0 and session.episode == 2
    assert session.press("a") and session.world.steps == 1
    assert session.summary() == "short: 1 step in episode 2, score 0"


def test_the_legend_lists_the_agent_first_and_no_floor():
    names = [name for _, name, _ in food_session().view().key_entries]
    assert names[0] == "agent" and "free" not in names and "food" in names


# --- the command ------------------------------------------------------------------------------


def test_play_without_a_terminal_is_a_one_line_error():
    result = CliRunner().invoke(app, ["play", "food"])
    assert result.exit_code == 2
    assert result.output == "nace: error: nace play needs an interactive terminal\n"


def test_play_help_explains_the_keys():
    result = CliRunner().invoke(app, ["play", "--help"], env={"COLUMNS": "100"})
    assert result.exit_code == 0
    for word in ("arrow", "w/a/s/d", "space", "restart", "quit", "--seed", "--slippery"):
        assert word in result.output.lower()


@contextmanager
def played(*args: str):
    game = InPty("play", *args)
    try:
        yield game
    finally:
        game.close()


def map_rows(screen: str) -> list[str]:
    return [line[2:14] for line in screen.splitlines() if line.startswith("│ ")]


def test_playing_food_in_a_terminal():
    with played("food", "--seed", "1") as game:
        screen = game.wait_for(r"step 0   score 0")
        assert map_rows(screen) == list(resolve_level("food").rows)
        assert "food  episode 1" in screen and "↑ w ↓ s ← a → d move" in screen

        screen = game.press(b"d", r"step 1   score 0")
        assert map_rows(screen)[4] == "o  x       o"
        screen = game.press(b"\x1b[A", r"step 2   score 0")
        assert map_rows(screen)[3] == "o  xoooooooo"
        screen = game.press(b"\x1b[A\x1b[A", r"step 4   score 0")  # two keys, one read
        assert map_rows(screen)[1] == "o  xo   f  o"
        game.press(b"\x1b[B", r"step 5   score 0")
        screen = game.press(b"ddddd\x1bOA", r"step 11   score 1 \(\+1\)")
        rows = map_rows(screen)
        assert rows[1] == "o   o   x  o"
        assert sum(row.count("f") for row in rows) == 1  # a new food somewhere else
        assert "step 11: food taken" in screen

        screen = game.press(b"z", r"'z' does nothing here")
        assert "step 11   score 1" in screen

        game.press(b"q", "food: 11 steps, score 1")
        assert game.exit_code() == 0
        assert termios.tcgetattr(game.slave) == game.settings_before
        assert "Traceback" not in game.text()


def test_ctrl_c_quits_cleanly_and_restores_the_terminal():
    with played("food") as game:
        game.wait_for(r"step 0")
        game.press(b"s", r"step 1")
        os.write(game.master, b"\x03")
        assert game.exit_code() == 0
        assert "food: 1 step, score 0" in game.text()
        assert termios.tcgetattr(game.slave) == game.settings_before


def test_r_restarts_the_episode():
    with played("food") as game:
        game.wait_for(r"step 0")
        game.press(b"dd", r"step 2")
        screen = game.press(b"r", r"episode 2")
        assert "step 0   score 0" in screen and "Episode 2 started." in screen
        os.write(game.master, b"q")
        assert game.exit_code() == 0


def test_sigterm_still_restores_the_terminal():
    with played("food") as game:
        game.wait_for(r"step 0")
        game.process.send_signal(signal.SIGTERM)
        assert game.exit_code() == 128 + signal.SIGTERM
        assert termios.tcgetattr(game.slave) == game.settings_before
