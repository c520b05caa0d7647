"""The tasks of :func:`nace_cli.study.pool.run_tasks` as Ray tasks, for a sweep that has
outgrown one machine (the ``ray`` extra).

Without an address this starts a Ray of its own on this machine with ``jobs`` CPUs and shuts
it down at the end, however the sweep ends; with one it joins that cluster and leaves it
running. Each task takes one CPU. Ray reports a task when it ends, not its progress."""

from __future__ import annotations

import logging
import os
from typing import Optional

from nace_cli.errors import MissingExtraError, NaceError
from nace_cli.study.pool import Finished, Task, Terminated, ignore_progress, signals_stop

WAIT_SECONDS = 0.5
"""Longest wait for a task to end before looking again (Ctrl-C is heard in between)."""


def _call(function, args):
    return function(*args, report=ignore_progress)


def require_ray() -> None:
    """A one-line error naming the extra where Ray is not installed."""
    try:
        import ray  # noqa: F401
    except ImportError:
        raise MissingExtraError("--backend ray", "ray") from None


def run_tasks_on_ray(tasks: list[Task], jobs: int, on_finished: Finished,
                     address: Optional[str] = None) -> None:
    """Run ``tasks`` as Ray tasks; ``on_finished(key, result, error)`` hears of each as it
    ends, with the exception it raised, if it did. Ctrl-C or an exception from
    ``on_finished`` cancels what is left."""
    require_ray()
    import ray

    if not tasks:
        return
    options = dict(include_dashboard=False, log_to_driver=False, ignore_reinit_error=True,
                   logging_level=logging.WARNING)
    if address is None:
        options.update(num_cpus=jobs)
    started_here = not ray.is_initialized()
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        ray.init(address=address, **options)
    except (ConnectionError, RuntimeError, ValueError) as error:
        first = (str(error).strip().splitlines() or [type(error).__name__])[0]
        raise NaceError(f"cannot start or reach Ray"
                        f"{'' if address is None else ' at ' + address}: {first}") from None
    pending: dict = {}
    seen = None
    try:
        with signals_stop() as seen:
            remote = ray.remote(num_cpus=1, max_retries=0)(_call)
            pending.update({remote.remote(task.function, task.args): task.key
                            for task in tasks})
            while pending:
                ended, _ = ray.wait(list(pending), num_returns=1, timeout=WAIT_SECONDS)
                for ref in ended:
                    key = pending.pop(ref)
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayTaskError as failure:  # the task raised
                        cause = getattr(failure, "cause", None)
                        on_finished(key, None,
                                    cause if isinstance(cause, Exception) else failure)
                    except ray.exceptions.RayError as failure:  # its worker died, say
                        on_finished(key, None, failure)
                    else:
                        on_finished(key, result, None)
    except BaseException as stopped:
        for ref in pending:
            ray.cancel(ref, force=True)
        if seen is not None and seen.terminated() and not isinstance(stopped, Terminated):
            raise Terminated() from stopped  # Ray turns it into a KeyboardInterrupt of its own
        raise
    finally:
        if started_here:
            ray.shutdown()
