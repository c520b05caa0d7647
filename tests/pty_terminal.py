"""A command run on a real pseudo-terminal, for end-to-end tests of what it draws and how it
answers keys."""

from __future__ import annotations

import fcntl
import os
import re
import select
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT = 10.0
"""Seconds any one wait on the child may take before the test fails (never hangs)."""


ANSI = re.compile(r"\x1b(\[[0-9;?]*[ -/]*[@-~]|[()][0-9A-B]|[=>78])")


class InPty:
    """``python -m nace_cli ARGS...`` run on a pseudo-terminal it has as its controlling
    terminal; the test is the keyboard and reads the screen."""

    def __init__(self, *args: str, rows: int = 30, cols: int = 100,
                 cwd: Path = ROOT) -> None:
        self.master, self.slave = os.openpty()
        fcntl.ioctl(self.slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        self.settings_before = termios.tcgetattr(self.slave)
        env = {key: value for key, value in os.environ.items()
               if key not in ("COLUMNS", "LINES", "NO_COLOR")}
        env["TERM"] = "xterm-256color"
        self.output = b""
        self.process = subprocess.Popen(
            [sys.executable, "-m", "nace_cli", *args], cwd=cwd, env=env,
            stdin=self.slave, stdout=self.slave, stderr=self.slave, start_new_session=True,
            preexec_fn=lambda: fcntl.ioctl(0, termios.TIOCSCTTY, 0))

    def read_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            readable, _, _ = select.select([self.master], [], [], min(left, 0.05))
            if readable:
                try:
                    self.output += os.read(self.master, 65536)
                except OSError:
                    return

    def text(self) -> str:
        return ANSI.sub("", self.output.decode("utf-8", errors="replace"))

    def screen(self) -> str:
        """The last frame drawn: Rich starts each one by homing the cursor."""
        last = self.output.decode("utf-8", errors="replace").rsplit("\x1b[H", 1)[-1]
        return ANSI.sub("", last)

    def wait_for(self, pattern: str) -> str:
        end = time.monotonic() + TIMEOUT
        while time.monotonic() < end:
            screen = self.screen()
            if re.search(pattern, screen):
                return screen
            if self.process.poll() is not None:
                break
            self.read_for(0.05)
        raise AssertionError(f"{pattern!r} never appeared; last screen:\n{self.screen()}")

    def press(self, keys: bytes, then: str) -> str:
        os.write(self.master, keys)
        return self.wait_for(then)

    def exit_code(self) -> int:
        end = time.monotonic() + TIMEOUT
        while self.process.poll() is None and time.monotonic() < end:
            self.read_for(0.05)
        self.read_for(0.1)
        assert self.process.poll() is not None, "the command did not end"
        return self.process.returncode

    def close(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait(timeout=TIMEOUT)
        os.close(self.master)
        os.close(self.slave)
