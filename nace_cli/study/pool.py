"""Independent tasks run in worker processes that end with the process that started them.

Both `nace eval --jobs` and `nace sweep` run their work here: a task is a picklable function
and its arguments, called in a worker with a ``report(done)`` callback for its progress. The
workers end with their parent however it ends:

- Ctrl-C at a terminal reaches the whole process group; the workers ignore it and the parent
  stops them;
- SIGINT or SIGTERM sent to the parent alone (as supervisors and job schedulers do) is raised
  in the parent as ``KeyboardInterrupt`` or :class:`Terminated`, which stops the workers;
- a parent killed outright leaves no time to stop anyone: each worker sees its parent gone
  within :data:`PARENT_CHECK_SECONDS` and exits.
"""

from __future__ import annotations

import multiprocessing
import os
import queue as queues
import signal
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Iterable, Iterator, Optional

PARENT_CHECK_SECONDS = 0.25
"""How often a worker looks whether its parent is still there."""


class Terminated(KeyboardInterrupt):
    """SIGTERM reached the process that runs the workers: it stops them as Ctrl-C does."""


@dataclass(frozen=True)
class Task:
    """``function(*args, report=...)`` to be called in a worker; ``key`` names it in the
    reports of its progress and its end."""

    key: Hashable
    function: Callable
    args: tuple = ()


Progress = Callable[[Hashable, int], None]
"""``on_progress(key, done)``: what a task reported of its progress, in the parent."""
Finished = Callable[[Hashable, Any, Optional[BaseException]], None]
"""``on_finished(key, result, error)``: a task ended, with its result or the exception it
raised (``error`` is None when it returned)."""

_progress_queue = None
"""In a worker process: where its tasks' progress goes."""


def _init_worker(progress, watch_parent: bool = False) -> None:
    """A worker leaves Ctrl-C to the parent, which stops it; and ends itself when the parent
    is gone, however it went (a SIGKILL leaves no time to stop anyone)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's: the parent ends it so
    global _progress_queue
    _progress_queue = progress
    if watch_parent:  # the process that started it: this one, or a fork server of its own
        threading.Thread(target=_end_with, args=(os.getppid(),), daemon=True,
                         name="nace-parent-watch").start()


def _end_with(parent: int) -> None:
    """Exit this process as soon as ``parent`` is no longer its parent (it died, and the
    process was handed to another)."""
    while os.getppid() == parent:
        time.sleep(PARENT_CHECK_SECONDS)
    os._exit(1)


def _call_in_worker(key: Hashable, function: Callable, args: tuple) -> Any:
    progress = _progress_queue
    return function(*args, report=lambda done: progress.put((key, done)))


def run_tasks(tasks: Iterable[Task], jobs: int, on_finished: Finished,
              on_progress: Optional[Progress] = None, *, keep_going: bool = False) -> None:
    """Run ``tasks``, ``jobs`` at a time: in this process, one after the other, for one job;
    else in worker processes. ``on_finished`` hears of each as it ends (in the order they end)
    and ``on_progress`` of its reports, both in this process.

    A task that raises ends the whole run, its exception going on, unless ``keep_going``: then
    ``on_finished`` hears the exception and the other tasks go on. An exception from either
    callback, Ctrl-C (a KeyboardInterrupt here), SIGINT or SIGTERM stops the workers and goes
    on (:class:`Terminated` for SIGTERM)."""
    tasks = list(tasks)
    if jobs <= 1 or len(tasks) <= 1:
        for task in tasks:
            report = None if on_progress is None else \
                (lambda done, key=task.key: on_progress(key, done))
            try:
                result = task.function(*task.args, report=report or ignore_progress)
            except Exception as error:
                if not keep_going:
                    raise
                on_finished(task.key, None, error)
            else:
                on_finished(task.key, result, None)
        return
    progress = multiprocessing.Queue()
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)),
                               initializer=_init_worker, initargs=(progress, True))
    ended: set = set()
    try:
        pending = {pool.submit(_call_in_worker, task.key, task.function, task.args): task.key
                   for task in tasks}
        with signals_stop():
            while pending:
                finished, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                _drain(progress, on_progress, ended)
                for future in finished:
                    key = pending.pop(future)
                    ended.add(key)
                    error = future.exception()
                    if error is not None and (not keep_going or _pool_broken(error)
                                              or not isinstance(error, Exception)):
                        raise error
                    on_finished(key, None if error else future.result(), error)
    except BaseException:
        _stop(pool)
        raise
    finally:
        progress.close()
        progress.cancel_join_thread()
    pool.shutdown()


class Signals:
    """The stopping signals that reached this process while :func:`signals_stop` was on."""

    def __init__(self) -> None:
        self.received: list[int] = []

    def terminated(self) -> bool:
        return signal.SIGTERM in self.received


@contextmanager
def signals_stop() -> Iterator[Signals]:
    """While inside, SIGTERM raises :class:`Terminated` and SIGINT ``KeyboardInterrupt`` in
    this process (in its main thread), whatever they did before; what it gives records them,
    for a library that turns the exception into another on its way out.

    A supervisor or a job scheduler stops a job by signalling its first process alone; so
    both must stop the workers too, SIGINT even where a shell that started this in the
    background made it ignore SIGINT. (Were this process killed outright, each worker sees
    its parent gone and ends.)"""
    seen = Signals()

    def stop(signum, frame) -> None:
        seen.received.append(signum)
        if signum == signal.SIGTERM:
            raise Terminated()
        raise KeyboardInterrupt()
    handlers = {}
    if threading.current_thread() is threading.main_thread():
        for number in (signal.SIGTERM, signal.SIGINT):
            handlers[number] = signal.signal(number, stop)
    try:
        yield seen
    finally:
        for number, handler in handlers.items():
            signal.signal(number, handler)


def ignore_progress(done: int) -> None:
    """The ``report`` of a task whose progress nobody follows."""


def _pool_broken(error: BaseException) -> bool:
    """A worker died (killed, out of memory): every task still in the pool is lost with it."""
    from concurrent.futures.process import BrokenProcessPool

    return isinstance(error, BrokenProcessPool)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers now, without waiting for their tasks."""
    processes = getattr(pool, "_processes", None) or {}  # the pool's own dict and thread:
    manager = getattr(pool, "_executor_manager_thread", None)  # it forgets both on shutdown
    pool.shutdown(wait=False, cancel_futures=True)
    workers = list(processes.values())
    for worker in workers:
        if worker.is_alive():
            worker.terminate()
    if manager is not None:  # it sees the pool broken, and reaps the workers itself
        manager.join()
    for worker in workers:
        worker.join()


def _drain(progress, on_progress: Optional[Progress], ended: set) -> None:
    while True:
        try:
            key, done = progress.get_nowait()
        except (queues.Empty, OSError, ValueError):
            return
        if on_progress is not None and key not in ended:
            on_progress(key, done)
