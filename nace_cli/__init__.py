"""nace: the Non-Axiomatic Causal Explorer learning ASCII grid worlds from scratch."""

from __future__ import annotations

import os
import sys

__version__ = "0.1.0"

COMPILED = ("nace_cli.agent.predictor", "nace_cli.agent.planner", "nace_cli.agent.caution",
            "nace_cli.agent.agent", "nace_cli.agent.hypothesizer", "nace_cli.agent.observer",
            "nace_cli.agent.state", "nace_cli.agent.rules")
"""The modules an install compiles with Cython where it can (``setup.py``): the agent's,
whose planner's search is where the time goes. The compiled modules are built from these
same sources and do exactly what they do."""

PURE_PYTHON = "NACE_PURE_PYTHON"
"""The environment variable that, set to anything but empty, makes a run import the pure
Python sources of :data:`COMPILED` even where compiled ones are installed (and makes a build
compile nothing)."""


def compiled_modules() -> list[str]:
    """Which of :data:`COMPILED` are imported, or would be, as compiled extensions."""
    from importlib.machinery import EXTENSION_SUFFIXES
    from importlib.util import find_spec

    return [name for name in COMPILED
            if (getattr(sys.modules.get(name), "__file__", None)
                or getattr(find_spec(name), "origin", None) or "").endswith(
                    tuple(EXTENSION_SUFFIXES))]


STALE_AFTER = 2.0
"""Seconds a source must be newer than its compiled module to be taken as edited since the
build: unpacking an install writes both within milliseconds, in no set order."""


class _Sources:
    """A finder that gives a module of :data:`COMPILED` from its ``.py`` source where
    :data:`PURE_PYTHON` is set, or where the source was edited after the module was compiled
    (an editable install not rebuilt since): a stale build never runs in its place."""

    @staticmethod
    def find_spec(name, path=None, target=None):
        if name not in COMPILED or not path:
            return None
        from importlib.machinery import EXTENSION_SUFFIXES
        from importlib.util import spec_from_file_location

        leaf = name.rpartition(".")[2]
        for folder in path:
            source = os.path.join(folder, leaf + ".py")
            if not os.path.exists(source):
                continue
            if os.environ.get(PURE_PYTHON):
                return spec_from_file_location(name, source)
            for suffix in EXTENSION_SUFFIXES:
                built = os.path.join(folder, leaf + suffix)
                if os.path.exists(built) and \
                        os.path.getmtime(source) > os.path.getmtime(built) + STALE_AFTER:
                    print(f"nace: {source} was changed after it was compiled; running it as "
                          "pure Python (rebuild: pip install -e .)", file=sys.stderr)
                    return spec_from_file_location(name, source)
            return None
        return None


sys.meta_path.insert(0, _Sources())
