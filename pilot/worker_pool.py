"""Worker processes that leave Ctrl-C to the parent, so an interrupt stops cleanly.

A terminal sends Ctrl-C (SIGINT) to every process of the foreground group; workers
that raised KeyboardInterrupt would each print a traceback. Workers started here
ignore it: the parent process gets the KeyboardInterrupt and ends them at once.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.context
import signal
import sys
from collections.abc import Callable, Iterable, Iterator
from typing import Any

__all__ = ["ignore_interrupts", "worker_context", "worker_map"]


def ignore_interrupts() -> None:
    """Worker initialiser: ignore SIGINT (the parent decides what Ctrl-C stops)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def worker_context(preload: str | None = None) -> multiprocessing.context.BaseContext:
    """The multiprocessing context of cuebench's worker processes: a forkserver.

    Its workers start from a clean interpreter (no inherited threads or OpenGL/rerun
    state), forked from one server per process. The server starts with the first pool
    and imports, once, every cuebench module this process has imported by then, and
    ``preload`` (the module of the function the workers run): each worker would import
    them anyway (MuJoCo, numba kernels, scipy), so that the workers of every later pool
    (a design's trade-off, then its fault campaign and loads sweep) start in
    milliseconds instead of importing them each.
    """
    context = multiprocessing.get_context("forkserver")
    if not _FORKSERVER_STARTED:
        _FORKSERVER_STARTED.append(True)
        imported = sorted(name for name in sys.modules if name.startswith("cuebench."))
        context.set_forkserver_preload(
            ["__main__", *imported, *([] if preload is None else [preload])])
    return context


_FORKSERVER_STARTED: list[bool] = []


@contextlib.contextmanager
def worker_map(workers: int) -> Iterator[Callable[[Callable[[Any], Any], Iterable[Any]], list]]:
    """A ``map(func, items)`` over ``workers`` processes (``workers`` <= 1: the builtin map).

    The pool is terminated on leaving, so an exception (Ctrl-C included) in the caller
    ends the workers at once. Suits ``scipy.optimize.differential_evolution(workers=…)``.

    Examples
    --------
    >>> with worker_map(1) as mapper:
    ...     list(mapper(abs, [-1, 2]))
    [1, 2]
    """
    if workers <= 1:
        yield map  # type: ignore[misc]
        return
    pool = worker_context().Pool(workers, initializer=ignore_interrupts)
    try:
        yield pool.map
    finally:
        pool.terminate()
        pool.join()
