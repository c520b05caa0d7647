"""The build: the modules where the agent's time goes, compiled by Cython into C extensions.

They are compiled from the very sources the package ships, unchanged, so the compiled agent
does exactly what the pure Python one does, only faster. Where a module cannot be compiled (no
C compiler at hand, say), or ``NACE_PURE_PYTHON`` is set when building, it is left as pure
Python and the install goes on. ``pyproject.toml`` says everything else.
"""

from __future__ import annotations

import os
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from nace_cli import COMPILED, PURE_PYTHON  # noqa: E402  (the root module imports little)


class BuildWherePossible(build_ext):
    """``build_ext`` that leaves a module it cannot compile as the pure Python it ships as,
    with a line saying so, instead of failing the install (setuptools' own ``optional``
    lets some failures through, a missing compiler among them)."""

    def build_extension(self, ext: Extension) -> None:
        try:
            super().build_extension(ext)
        except Exception as error:  # noqa: BLE001  (whatever the compiler did, the source runs)
            print(f"nace: {ext.name} not compiled ({error}); it runs as pure Python",
                  file=sys.stderr)


def extensions() -> list[Extension]:
    if os.environ.get(PURE_PYTHON):
        return []
    try:
        from Cython.Build import cythonize
    except ImportError:  # a build without Cython: pure Python, as the sources are
        return []
    modules = [Extension(name, [name.replace(".", "/") + ".py"]) for name in COMPILED]
    # annotation_typing off: Cython would otherwise take ``x: int`` and ``cells: bytes`` for
    # exact types and refuse a numpy integer or a bytearray that Python takes; off, the
    # compiled code keeps Python's semantics exactly (and was faster: docs/agent.md)
    return cythonize(modules, build_dir="build/cython", quiet=True,
                     compiler_directives={"language_level": "3", "annotation_typing": False})


if __name__ == "__main__":  # as a build runs it; tests import it
    setup(ext_modules=extensions(), cmdclass={"build_ext": BuildWherePossible},
          options={"build_ext": {"parallel": os.cpu_count() or 1}})
