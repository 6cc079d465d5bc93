"""Run independent tasks in parallel: local processes, or a Dask distributed cluster.

A campaign is a list of independent scenarios. :func:`run_parallel` maps a function
over them and never lets one failure stop the others: each task's outcome is either
its value or the error it raised (a worker that dies is reported the same way).
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from pilot.progress import Progress
from pilot.validation import InputError

__all__ = ["SchedulerError", "TaskOutcome", "run_parallel"]


class SchedulerError(InputError):
    """A Dask scheduler that cannot be reached, or a bad worker count."""


@dataclass(frozen=True)
class TaskOutcome:
    """What one task gave: its ``value``, or the ``error`` it raised (one line)."""

    index: int
    value: Any = None
    error: str | None = None
    traceback: str | None = None

    @property
    def ok(self) -> bool:
        """True when the task returned normally."""
        return self.error is None


def _outcome_of_error(index: int, err: BaseException) -> TaskOutcome:
    detail = "".join(traceback.format_exception(type(err), err, err.__traceback__))
    return TaskOutcome(index, error=f"{type(err).__name__}: {err}", traceback=detail)


def _serial(func: Callable[[Any], Any], items: Sequence[Any], progress: Progress) -> list:
    outcomes = []
    for index, item in enumerate(items):
        try:
            outcomes.append(TaskOutcome(index, value=func(item)))
        except Exception as err:  # a failed task is reported, the others go on
            outcomes.append(_outcome_of_error(index, err))
        progress.advance()
    return outcomes


def _local(
    func: Callable[[Any], Any], items: Sequence[Any], workers: int, progress: Progress
) -> list:
    # forkserver: workers start from a clean interpreter (no inherited threads or
    # OpenGL/rerun state) but share its imports, which is cheaper than spawn.
    context = multiprocessing.get_context("forkserver")
    outcomes: list[TaskOutcome | None] = [None] * len(items)
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=context) as pool:
        futures = {pool.submit(func, item): index for index, item in enumerate(items)}
        for future in concurrent.futures.as_completed(futures):
            index = futures[future]
            try:
                outcomes[index] = TaskOutcome(index, value=future.result())
            except Exception as err:  # includes a worker that died (BrokenProcessPool)
                outcomes[index] = _outcome_of_error(index, err)
            progress.advance()
    return outcomes  # type: ignore[return-value]


def _dask(
    func: Callable[[Any], Any],
    items: Sequence[Any],
    scheduler: Any,
    progress: Progress,
    timeout_s: float,
) -> list:
    from dask.distributed import Client, as_completed

    if isinstance(scheduler, str):
        try:
            client = Client(scheduler, timeout=f"{timeout_s}s")
        except (OSError, TimeoutError) as err:
            raise SchedulerError(f"--scheduler {scheduler}: cannot connect ({err})") from None
        owns_client = True
    else:  # an existing Client (or a LocalCluster) for library use
        client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        owns_client = not isinstance(scheduler, Client)
    try:
        futures = client.map(func, list(items), pure=False)
        index_of = {future.key: index for index, future in enumerate(futures)}
        outcomes: list[TaskOutcome | None] = [None] * len(items)
        for future in as_completed(futures):
            index = index_of[future.key]
            if future.status == "finished":
                outcomes[index] = TaskOutcome(index, value=future.result())
            else:
                outcomes[index] = _outcome_of_error(index, future.exception())
            progress.advance()
        return outcomes  # type: ignore[return-value]
    finally:
        if owns_client:
            client.close()


def run_parallel(
    func: Callable[[Any], Any],
    items: Sequence[Any],
    *,
    workers: int | None = None,
    scheduler: Any = None,
    progress: bool = False,
    label: str = "tasks",
    connect_timeout_s: float = 10.0,
) -> list[TaskOutcome]:
    """Map ``func`` over ``items``; return one :class:`TaskOutcome` per item, in order.

    Parameters
    ----------
    func : callable
        A picklable function of one item (module-level, or a ``functools.partial``).
    items : sequence
        The tasks' inputs (picklable).
    workers : int, optional
        Local worker processes; default: the machine's cores. 1 runs in this process.
    scheduler : str or dask Client or cluster, optional
        Run on this Dask distributed scheduler instead (an address such as
        ``tcp://host:8786``, a ``Client`` or a ``LocalCluster``).
    progress : bool
        Print one progress line per finished task on stderr.
    label : str
        The progress lines' label.
    connect_timeout_s : float
        How long to try to reach a scheduler given by address [s].
    """
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise SchedulerError(f"workers must be >= 1 (got {workers})")
    tracker = Progress(label, len(items), enabled=progress)
    if not items:
        return []
    if scheduler is not None:
        return _dask(func, items, scheduler, tracker, connect_timeout_s)
    count = min(workers or os.cpu_count() or 1, len(items))
    if count == 1:
        return _serial(func, items, tracker)
    return _local(func, items, count, tracker)
