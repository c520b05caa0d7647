"""The agent's steps without the cyclic garbage collector.

Deciding and learning make a great many short-lived tuples, lists and dicts (predictions,
rule groups, matches), and no reference cycles: reference counting frees all of it. Left on,
the collector runs every few hundred allocations and walks the young objects, and then and
again the whole heap, which holds the caches of thousands of predictions; on
Dynamic-Obstacles-6x6 that was a sixth of the run (docs/agent.md, "Speed"). Paused, it runs
again at the first allocation after the step, so a cycle made anyway is collected a step
later, not never.
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator


@contextmanager
def paused_collection() -> Iterator[None]:
    """No cyclic garbage collection inside; as it was after (nested pauses are fine)."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()
