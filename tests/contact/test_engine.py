"""The engines survive a lost worker: its tasks are sent again (with the shared objects it
held, when no other copy is left), and a run that keeps losing workers, or its scheduler,
ends with one :class:`~contact.engine.EngineError` line.

A task here kills its own worker process (SIGKILL, as the system's out-of-memory killer
does) the first time it runs, marked by a file, and returns a sum of the shared array after:
the right values coming back are the proof that the task ran again, with the array.
"""

import os
import re
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from contact.engine import DaskEngine, EngineError, LocalEngine
from tests import cluster


def _dies_once(shared, i, marker):
    """``shared.sum() + i``, after killing this worker the first time ``marker`` is seen."""
    marker = Path(marker)
    if i == 1 and not marker.exists():
        marker.write_text("killed once")
        os.kill(os.getpid(), signal.SIGKILL)
    return float(shared.sum()) + i


def _always_dies(shared, i):
    if i == 1:
        os.kill(os.getpid(), signal.SIGKILL)
    return i


def _slow(shared, i):
    time.sleep(1.0)
    return float(shared.sum()) + i


def _drain(engine, pending: dict) -> dict:
    """{label: result} of every task of ``pending`` ({task: label}), as they finish."""
    out = {}
    while pending:
        for fut in engine.wait_any(pending):
            out[pending.pop(fut)] = fut.result()
    return out


def _results(engine, fn, n, *more):
    shared = engine.share(np.ones(100))
    return _drain(engine, {engine.submit(fn, shared, i, *more): i for i in range(n)})


def test_local_workers_survive_a_killed_worker(tmp_path):
    # before: BrokenProcessPool from every task of the pool
    with LocalEngine(2) as engine:
        out = _results(engine, _dies_once, 5, str(tmp_path / "marker"))
    assert (tmp_path / "marker").exists()  # the worker was killed
    assert out == {i: 100.0 + i for i in range(5)}


def test_local_workers_that_keep_dying_end_with_one_error():
    start = time.monotonic()
    with pytest.raises(EngineError, match=r"a local worker process died .* 4 times over one "
                                          r"task; "
                                          r"what finished is kept \(run again to go on\)"):
        with LocalEngine(2) as engine:
            _results(engine, _always_dies, 3)
    assert time.monotonic() - start < 60


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_local_cluster_survives_a_killed_worker(tmp_path, jobs):
    # before: FutureCancelledError ("already forgotten"): the scattered array was lost with
    # the only worker that held it (with one worker; with two, when the second had not yet
    # joined at the scatter, or had left)
    with DaskEngine(None, jobs) as engine:
        out = _results(engine, _dies_once, 4, str(tmp_path / "marker"))
    assert (tmp_path / "marker").exists()
    assert out == {i: 100.0 + i for i in range(4)}


def test_a_local_cluster_whose_task_kills_every_worker_ends_with_one_error():
    with pytest.raises(EngineError, match="lost the workers running a task 4 times over one "
                                          "task|died each time"):
        with DaskEngine(None, 2) as engine:
            _results(engine, _always_dies, 3)


@pytest.fixture
def lone_scheduler(tmp_path):
    """A scheduler and one worker without a nanny (nothing restarts it), separate processes:
    (address, scheduler, worker)."""
    address, procs = cluster.start(tmp_path, 1, nanny=False)
    try:
        yield address, procs[0], procs[1]
    finally:
        cluster.stop(procs)


@pytest.mark.parametrize("lost", ["worker", "scheduler"])
def test_a_lost_scheduler_or_its_last_worker_ends_with_one_error(lone_scheduler, lost):
    address, scheduler, worker = lone_scheduler
    engine = DaskEngine(address, worker_timeout=3)
    try:
        shared = engine.share(np.ones(100))
        pending = {engine.submit(_slow, shared, i): i for i in range(4)}
        first = engine.wait_any(pending)  # one finished: then the loss
        done = {pending.pop(f): f.result() for f in first}
        assert done and all(v == 100.0 + i for i, v in done.items())
        (worker if lost == "worker" else scheduler).kill()
        start = time.monotonic()
        words = "has had no worker for 3 s" if lost == "worker" else \
            "stopped answering (the connection to it is lost)"
        with pytest.raises(EngineError, match=re.escape(
                f"the scheduler at {address} {words}; what finished is kept (run again to "
                "go on)")):
            _drain(engine, pending)
        assert time.monotonic() - start < 30
    finally:
        engine.close()


def _alone(i):
    time.sleep(1.0)
    return i


def test_a_task_without_shared_input_on_a_cluster_left_without_workers_ends(lone_scheduler):
    # such a task (a map's structure) is not cancelled when the last worker goes: it waits
    # in the scheduler for one, and the engine waited with it for ever
    address, _, worker = lone_scheduler
    engine = DaskEngine(address, worker_timeout=3)
    try:
        pending = {engine.submit(_alone, i): i for i in range(3)}
        time.sleep(0.3)
        worker.kill()
        start = time.monotonic()
        with pytest.raises(EngineError, match=re.escape(
                f"the scheduler at {address} has had no worker for 3 s")):
            _drain(engine, pending)
        assert time.monotonic() - start < 20
    finally:
        engine.close()


def test_a_pool_broken_while_idle_is_replaced_at_the_next_task(tmp_path):
    # a worker killed between two tasks (the caller writing a result): the next submit met
    # the broken pool and raised BrokenProcessPool, an internal error
    import concurrent.futures as cf

    with LocalEngine(2) as engine:
        first = engine.submit(_alone, 0)
        assert engine.wait_any([first]) == {first} and first.result() == 0
        for p in list(engine._pool._processes.values()):
            os.kill(p.pid, signal.SIGKILL)
        deadline = time.monotonic() + 10
        while not engine._pool._broken and time.monotonic() < deadline:
            time.sleep(0.05)
        assert engine._pool._broken
        fut = engine.submit(_alone, 1)
        assert isinstance(fut.future, cf.Future)
        assert {f.result() for f in engine.wait_any([fut])} == {1}
