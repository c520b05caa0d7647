"""User-facing errors: one line that names the file, row and column where they apply."""

from __future__ import annotations

from pathlib import Path


class NaceError(Exception):
    """A problem with user input that the CLI reports as one line and exit code 2."""

    def __init__(self, message: str, path: str | Path | None = None,
                 line: int | None = None, column: int | None = None) -> None:
        self.message = message
        self.path = None if path is None else str(path)
        self.line = line
        self.column = column
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = self.path
            if self.line is not None:
                where += f":{self.line}"
                if self.column is not None:
                    where += f":{self.column}"
            where += ": "
        return where + self.message


class LevelError(NaceError):
    """A level file that cannot be loaded."""


class KnowledgeError(NaceError):
    """A knowledge file that cannot be loaded or written."""


class TargetError(NaceError):
    """A run target (level, level file or ``minigrid:ENV_ID``) that cannot be opened."""


class MissingExtraError(NaceError):
    """An optional dependency that a command needs is not installed."""

    def __init__(self, what: str, extra: str) -> None:
        super().__init__(f"{what} needs the '{extra}' extra: pip install \"nace[{extra}]\" "
                         f"(or, in a source checkout, pip install \".[{extra}]\")")
        self.extra = extra
