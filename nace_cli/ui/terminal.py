"""Single keys from a real terminal: a mode switch that always undoes itself, and key names.

``raw_keys()`` turns off line buffering, echo and the keys that send signals (so Ctrl-C
arrives as the byte ``\\x03`` and the caller decides what it means), and restores the terminal
exactly as it was on every way out: normal exit, exception, KeyboardInterrupt and SIGTERM.
Output processing is left alone, so ``\\n`` still starts a new line and Rich draws as usual.
"""

from __future__ import annotations

import os
import select
import signal
import sys
import termios
import threading
from contextlib import contextmanager
from typing import Iterator, Optional, TextIO

from nace_cli.errors import NaceError

ESCAPE_TIMEOUT = 0.05
"""Seconds to wait for the rest of an escape sequence before taking ESC as a key of its own."""
MAX_SEQUENCE = 16
"""Bytes read at most for one escape sequence, so a garbled one cannot swallow later keys."""

_ARROWS = {"A": "up", "B": "down", "C": "right", "D": "left", "H": "home", "F": "end"}
_TILDE_KEYS = {"1": "home", "2": "insert", "3": "delete", "4": "end", "5": "page-up",
               "6": "page-down", "7": "home", "8": "end"}
_NAMED = {"\r": "enter", "\n": "enter", " ": "space", "\t": "tab", "\x7f": "backspace",
          "\x08": "backspace", "\x1b": "escape"}
_IFLAG, _LFLAG, _CC = 0, 3, 6


def is_terminal(stream: TextIO) -> bool:
    """Whether ``stream`` is an interactive terminal."""
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # closed, or not a real file
        return False


def require_terminal(*streams: TextIO, command: str = "nace play") -> None:
    """Raise a NaceError unless every stream is an interactive terminal."""
    if not all(is_terminal(stream) for stream in streams):
        raise NaceError(f"{command} needs an interactive terminal")


@contextmanager
def raw_keys(stream: Optional[TextIO] = None) -> Iterator[int]:
    """Put the terminal behind ``stream`` (stdin by default) into key-at-a-time mode and give
    its file descriptor, for :func:`read_key`."""
    stream = sys.stdin if stream is None else stream
    require_terminal(stream)
    fd = stream.fileno()
    try:
        saved = termios.tcgetattr(fd)
    except termios.error as error:
        raise NaceError(f"cannot set up the terminal: {error}") from None
    mode = [list(part) if isinstance(part, list) else part for part in saved]
    mode[_LFLAG] &= ~(termios.ECHO | termios.ICANON | termios.ISIG | termios.IEXTEN)
    mode[_IFLAG] &= ~termios.IXON  # Ctrl-S and Ctrl-Q are keys, not flow control
    mode[_CC][termios.VMIN] = 1
    mode[_CC][termios.VTIME] = 0
    restore_sigterm = _exit_on_sigterm()
    try:
        termios.tcsetattr(fd, termios.TCSANOW, mode)
        yield fd
    finally:
        # Keys typed but not read belong to this program, not to the shell that follows it.
        try:
            termios.tcflush(fd, termios.TCIFLUSH)
        except termios.error:
            pass
        termios.tcsetattr(fd, termios.TCSANOW, saved)
        restore_sigterm()


def _exit_on_sigterm():
    """Make SIGTERM unwind the stack (so ``finally`` blocks restore the terminal); gives the
    function that puts the previous handler back."""
    if threading.current_thread() is not threading.main_thread():
        return lambda: None

    def leave(signum, frame):
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, leave)
    return lambda: signal.signal(signal.SIGTERM, previous)


def read_key(fd: int, timeout: Optional[float] = None) -> Optional[str]:
    """The next key pressed, by name: 'up', 'down', 'left', 'right', 'enter', 'space',
    'escape', 'ctrl-c' (and other 'ctrl-X'), 'backspace', 'tab', 'home', 'delete', ... or
    the character itself; 'unknown' for an escape sequence without a name here.

    Waits at most ``timeout`` seconds (for ever if None) and gives None when no key came.
    Raises EOFError when the terminal has gone away.
    """
    if not _ready(fd, timeout):
        return None
    first = _read_byte(fd)
    if first == 0x1B:
        return _escape_sequence(fd)
    char = _utf8_char(fd, first)
    if char in _NAMED:
        return _NAMED[char]
    if len(char) == 1 and ord(char) < 0x20:
        return f"ctrl-{chr(ord(char) + 0x60)}"
    return char


def _ready(fd: int, timeout: Optional[float]) -> bool:
    readable, _, _ = select.select([fd], [], [], timeout)
    return bool(readable)


def _read_byte(fd: int) -> int:
    try:
        data = os.read(fd, 1)
    except OSError as error:  # EIO once the other side of a pseudo-terminal has closed
        raise EOFError(str(error)) from None
    if not data:
        raise EOFError("end of input")
    return data[0]


def _utf8_char(fd: int, first: int) -> str:
    length = 4 if first >= 0xF0 else 3 if first >= 0xE0 else 2 if first >= 0xC0 else 1
    data = bytes([first])
    while len(data) < length and _ready(fd, ESCAPE_TIMEOUT):
        data += bytes([_read_byte(fd)])
    return data.decode("utf-8", errors="replace")


def _escape_sequence(fd: int) -> str:
    """After an ESC: a CSI (``ESC [``) or SS3 (``ESC O``) sequence, Alt plus a key, or ESC
    alone when nothing follows quickly."""
    if not _ready(fd, ESCAPE_TIMEOUT):
        return "escape"
    second = _read_byte(fd)
    if second == ord("O"):
        if not _ready(fd, ESCAPE_TIMEOUT):
            return "alt-O"
        return _ARROWS.get(chr(_read_byte(fd)), "unknown")
    if second != ord("["):
        key = _utf8_char(fd, second)
        return "escape" if key == "\x1b" else f"alt-{key}"
    # CSI: parameter and intermediate bytes (0x20-0x3F), then one final byte (0x40-0x7E).
    # Modified arrows (ESC [ 1 ; 5 A for Ctrl-Up) name the same key as plain ones.
    body = ""
    while len(body) < MAX_SEQUENCE and _ready(fd, ESCAPE_TIMEOUT):
        byte = _read_byte(fd)
        if 0x40 <= byte <= 0x7E:
            final = chr(byte)
            if final == "~":
                return _TILDE_KEYS.get(body.split(";")[0], "unknown")
            return _ARROWS.get(final, "unknown")
        body += chr(byte)
    return "unknown"
