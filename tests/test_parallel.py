"""Tests of bench.parallel: local process pool, serial, and a Dask LocalCluster."""

import math

import pytest
from cuebench.bench.parallel import SchedulerError, run_parallel

ITEMS = [4.0, -1.0, 9.0, 16.0]


def _check(outcomes):
    assert [o.index for o in outcomes] == [0, 1, 2, 3]
    assert [o.ok for o in outcomes] == [True, False, True, True]
    assert [o.value for o in outcomes if o.ok] == [2.0, 3.0, 4.0]
    assert "ValueError: math domain error" in outcomes[1].error
    assert "Traceback" in outcomes[1].traceback


@pytest.mark.parametrize("workers", [1, 2])
def test_local_runs_every_task_and_reports_failures(workers):
    _check(run_parallel(math.sqrt, ITEMS, workers=workers))


def test_dask_local_cluster_runs_every_task_and_reports_failures(dask_scheduler):
    _check(run_parallel(math.sqrt, ITEMS, scheduler=dask_scheduler))


def test_unreachable_scheduler_is_an_input_error():
    with pytest.raises(SchedulerError, match="cannot connect"):
        run_parallel(math.sqrt, ITEMS, scheduler="tcp://127.0.0.1:1", connect_timeout_s=1.0)


def test_bad_worker_count():
    with pytest.raises(SchedulerError, match="workers must be >= 1"):
        run_parallel(math.sqrt, ITEMS, workers=0)


def test_no_items():
    assert run_parallel(math.sqrt, []) == []


CALLS: list[float] = []


def _counted_sqrt(value: float) -> float:
    CALLS.append(value)
    return math.sqrt(value)


def test_a_rerun_takes_finished_tasks_from_the_cache(tmp_path):
    from cuebench.bench.task_cache import TaskCache

    cache = TaskCache(tmp_path)
    CALLS.clear()
    run_parallel(_counted_sqrt, [4.0, 9.0], workers=1, cache=cache)
    outcomes = run_parallel(_counted_sqrt, [4.0, 9.0, 16.0, -1.0], workers=1, cache=cache)
    assert CALLS == [4.0, 9.0, 16.0, -1.0]  # 4 and 9 ran once; the failure is not stored
    assert [o.value for o in outcomes[:3]] == [2.0, 3.0, 4.0] and not outcomes[3].ok
    assert len(list(tmp_path.glob("*.pickle"))) == 3


def test_interrupted_outcomes_mark_what_did_not_finish():
    from cuebench.bench.parallel import INTERRUPTED, Interrupted, TaskOutcome

    stop = Interrupted([TaskOutcome(0, value=1.0), TaskOutcome(1, error=INTERRUPTED)])
    assert isinstance(stop, KeyboardInterrupt) and str(stop) == "1 of 2 tasks finished"
