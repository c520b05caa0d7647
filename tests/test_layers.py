"""The architecture holds: the simulator, the agent and the evaluation library import no user
interface and no third-party environment; only adapters do, and only when used."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "nace_cli"
FORBIDDEN = ("rich", "typer", "gymnasium", "minigrid", "matplotlib")


def test_world_agent_and_evaluation_import_no_ui_and_no_minigrid():
    code = ("import sys, nace_cli.world, nace_cli.agent.agent, nace_cli.study.evaluation, "
            "nace_cli.targets, nace_cli.adapters.minigrid, nace_cli.study.plotting\n"
            "print(sorted(m for m in ('rich', 'typer', 'gymnasium', 'minigrid', 'matplotlib') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"


def test_the_command_line_starts_without_the_agent():
    """`nace levels` and `--help` answer without loading numpy, the agent, the live view or the
    evaluation: each command imports what it needs when it runs. Nor pydantic, which Typer
    0.29 and later import on every command (pyproject.toml keeps Typer below it), nor Rich's
    console, which takes longer to import than the rest of `nace levels` takes to run."""
    heavy = ("numpy", "pydantic", "nace_cli.agent.agent", "nace_cli.agent.hypothesizer",
             "nace_cli.runner", "nace_cli.study.evaluation", "nace_cli.ui.live", "rich.live",
             "rich.progress", "rich.console")
    code = ("import sys\nfrom nace_cli.cli import main\n"
            "try:\n    main(['levels'])\nexcept SystemExit:\n    pass\n"
            f"print('loaded:', sorted(m for m in {heavy!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert "food-with-cat" in out
    assert out.strip().splitlines()[-1] == "loaded: []"


def imported_modules(source: str) -> set[str]:
    """Every module an ``import`` or ``from ... import`` names, anywhere in the code (inside
    functions too), and what ``importlib.import_module`` / ``__import__`` get as a literal."""
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
        elif isinstance(node, ast.Call) and node.args and \
                isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
            function = node.func
            called = function.attr if isinstance(function, ast.Attribute) else \
                getattr(function, "id", "")
            if called in ("import_module", "__import__"):
                names.add(node.args[0].value)
    return names


def test_the_checker_sees_imports_inside_functions():
    source = "def f():\n    import rich.console\n    from matplotlib import pyplot\n"
    assert {"rich.console", "matplotlib"} <= imported_modules(source)
    assert "typer" in imported_modules("import importlib\nimportlib.import_module('typer')\n")


def test_world_and_agent_import_no_ui_and_no_environment_package():
    checked = 0
    for folder in ("world", "agent"):
        for source in sorted((PACKAGE / folder).rglob("*.py")):
            for name in imported_modules(source.read_text(encoding="utf-8")):
                top = name.split(".")[0]
                assert top not in FORBIDDEN, (source.relative_to(PACKAGE), name)
                assert not name.startswith("nace_cli.adapters"), (source.name, name)
            checked += 1
    assert checked >= 10
