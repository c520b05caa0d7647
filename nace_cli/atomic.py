"""Files written atomically, and output paths checked before any work is done.

:func:`write_atomic` writes to a temporary file in the target's own folder, flushes it to disk
and renames it onto the target, so that a reader sees the old file or the whole new one, never
half of one; the temporary file is removed whatever goes wrong (Ctrl-C included), and the new
file gets the permissions a plain ``open`` would give it (``0o666`` less the umask), not
``mkstemp``'s ``0o600``.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import IO, Callable

from nace_cli.errors import NaceError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: Path, write: Callable[[IO], None], *, binary: bool = False,
                 error: type[NaceError] = NaceError) -> None:
    """Call ``write(stream)`` on a temporary file beside ``path``, then rename it onto ``path``;
    a missing folder is made. An OS error is a one-line ``error`` naming ``path``."""
    path = Path(path)
    folder = path.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp",
                                             dir=folder)
    except OSError as problem:
        raise error(f"cannot write: {problem.strerror or problem}", path) from None
    try:
        try:
            mode = "wb" if binary else "w"
            options = {} if binary else {"encoding": "utf-8", "newline": ""}
            with os.fdopen(handle, mode, **options) as stream:
                write(stream)
                stream.flush()
                os.fsync(stream.fileno())
            os.chmod(temporary, 0o666 & ~_umask())
            os.replace(temporary, path)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
    except OSError as problem:
        raise error(f"cannot write: {problem.strerror or problem}", path) from None


def check_output(path: Path, error: type[NaceError] = NaceError) -> None:
    """Refuse, before any work, an output path that cannot be written: one that is a
    directory, one under a file (``x.csv/y.csv`` with ``x.csv`` a file), or one in a folder
    (or, for a missing folder, its nearest existing ancestor) that is not writable. Missing
    folders are fine: they are made when the file is written."""
    path = Path(path)
    if path.is_dir():
        raise error("is a directory; give a file name", path)
    folder = path.parent
    while not folder.exists():
        if folder.is_symlink():  # a dangling link
            raise error(f"{folder} is a broken link", path)
        folder = folder.parent
    if not folder.is_dir():
        raise error(f"{folder} is not a directory", path)
    if not os.access(folder, os.W_OK | os.X_OK):  # the rename needs the folder writable
        raise error(f"cannot write in {folder}: permission denied", path)
