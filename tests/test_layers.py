"""The architecture holds: the simulator, the agent and the evaluation library import no user
interface and no third-party environment; only adapters do, and only when used."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "nace_cli"


def test_world_agent_and_evaluation_import_no_ui_and_no_minigrid():
    code = ("import sys, nace_cli.world, nace_cli.agent.agent, nace_cli.evaluation, "
            "nace_cli.targets, nace_cli.adapters.minigrid, nace_cli.plotting\n"
            "print(sorted(m for m in ('rich', 'typer', 'gymnasium', 'minigrid', 'matplotlib') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"


def test_world_and_agent_never_mention_the_adapters():
    for folder in ("world", "agent"):
        for source in (PACKAGE / folder).glob("*.py"):
            text = source.read_text(encoding="utf-8")
            for word in ("adapters", "minigrid", "gymnasium"):
                assert word not in text, (source.name, word)
