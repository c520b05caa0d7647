"""What every command-line test shares: ``nace`` runs the command in a fresh directory."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from nace_cli.cli import app


@pytest.fixture
def nace(tmp_path, monkeypatch):
    """Run `nace ARGS...` in a fresh directory (so .nace/ is written there); gives the result."""
    monkeypatch.chdir(tmp_path)
    for name in ("FORCE_COLOR", "TTY_COMPATIBLE", "TTY_INTERACTIVE", "CLICOLOR_FORCE"):
        monkeypatch.delenv(name, raising=False)
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "120"})
    return invoke
