"""The build: the modules where the agent's time goes, compiled by Cython into C extensions.

They are compiled from the very sources the package ships, unchanged, so the compiled agent
does exactly what the pure Python one does, only faster. Where no C compiler is at hand (or
``NACE_PURE_PYTHON`` is set when building), each module is left as pure Python and the
install goes on: ``optional=True``. ``pyproject.toml`` says everything else.
"""

from __future__ import annotations

import os
import sys

from setuptools import Extension, setup

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from nace_cli import COMPILED  # noqa: E402  (the package's root module imports nothing)


def extensions() -> list[Extension]:
    if os.environ.get("NACE_PURE_PYTHON"):
        return []
    try:
        from Cython.Build import cythonize
    except ImportError:  # a build without Cython: pure Python, as the sources are
        return []
    modules = [Extension(name, [name.replace(".", "/") + ".py"], optional=True)
               for name in COMPILED]
    # annotation_typing off: Cython would otherwise take ``x: int`` and ``cells: bytes`` for
    # exact types and refuse a numpy integer or a bytearray that Python takes; off, the
    # compiled code keeps Python's semantics exactly (and was faster: docs/agent.md)
    return cythonize(modules, build_dir="build/cython", quiet=True,
                     compiler_directives={"language_level": "3", "annotation_typing": False})


setup(ext_modules=extensions(), options={"build_ext": {"parallel": os.cpu_count() or 1}})
