"""Where the runs of a sweep or a map execute: this process, local worker processes, or Dask.

Every engine has the same small interface, so that the code that plans runs (a sweep, an
adaptive map) does not care where they go:

- ``submit(fn, *args)`` returns a future (``result()`` gives the value or raises the task's
  error);
- ``wait_any(futures)`` blocks until at least one of them is done and returns those done, so
  that a caller can submit new runs as results come back (the bisection of an adaptive map);
- ``share(obj)`` makes a large argument used by many runs (a modal interface) available to
  the workers once, and returns what to pass to ``submit`` in its place;
- ``close()`` (or ``with``) stops what the engine started.

A task keeps what it runs, so that an engine that loses a worker sends the worker's tasks
again, elsewhere or to its replacement (and the shared objects the worker held, when no other
worker has them): a local worker killed by the system, a Dask worker lost with the shared
modal interface. A task lost more than ``RETRIES`` times ends the run with
:class:`EngineError`, as do a cluster left without a worker for ``WORKER_TIMEOUT`` seconds and
a lost scheduler; what finished by then was handed back to the caller (and written: the run
resumes from it).

:class:`LocalEngine` runs the tasks in this process (``jobs`` = 1) or in ``jobs`` worker
processes (``concurrent.futures``, forkserver: forking a process that holds threads, numba's or
BLAS's, can deadlock). :class:`DaskEngine` sends them to a Dask distributed scheduler: an
existing one (``address``, started with ``dask scheduler`` and fed by ``dask worker ADDRESS``
processes, each running this project's environment) or a ``LocalCluster`` of ``jobs``
single-threaded worker processes on this machine. ``dask`` and ``distributed`` are imported
only by :class:`DaskEngine`.

Task functions and their arguments travel by pickle, so they must be importable module-level
functions; results come back to the caller (the workers need not share its file system).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import logging
import multiprocessing
import os
import signal
import sys
import threading
import time
import warnings
from concurrent.futures.process import BrokenProcessPool

__all__ = ["DaskEngine", "EngineError", "Interrupted", "LocalEngine", "open_engine"]

CONNECT_TIMEOUT = 5.0  # s to reach a scheduler
WORKER_TIMEOUT = 10.0  # s for a reached scheduler to have a worker
RETRIES = 3  # times a task may be lost with its worker and sent again


class EngineError(ValueError):
    """The engine cannot run anything (an unreachable scheduler, no workers)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep or a map: ``done`` of ``total`` ``unit`` (speeds, runs) were
    finished and written; the engine's workers are stopped."""

    def __init__(self, done: int, total: int, unit: str = "speeds"):
        super().__init__(f"interrupted after {done} of {total} {unit}")
        self.done, self.total, self.unit = done, total, unit


def _greets(address: str, timeout: float) -> None:
    """Refuse, within ``timeout`` seconds, a tcp:// address where something listens that is
    not a Dask scheduler (an HTTP server, a silent listener: Dask's client waits for them for
    ever): a scheduler sends its handshake as soon as it accepts, a frame count first (a
    little-endian 64-bit length). Other schemes are left to Dask."""
    import socket
    import struct

    scheme, _, rest = address.rpartition("://")
    if scheme not in ("", "tcp"):
        return
    host, _, port = rest.rpartition(":")
    if not host or not port.isdigit():
        return  # Dask's own message names the address
    what = f"--scheduler {address}: "
    try:
        s = socket.create_connection((host.strip("[]"), int(port)), timeout=timeout)
    except OSError as err:  # refused, unreachable, or no answer (TimeoutError)
        raise EngineError(f"{what}no Dask scheduler answers there within {timeout:g} s "
                          f"({type(err).__name__}: {err or 'no answer'}); start one with "
                          "`dask scheduler` and its workers with `dask worker ADDRESS`") \
            from None
    head, deadline = b"", time.monotonic() + timeout
    with s:
        try:
            while len(head) < 8 and time.monotonic() < deadline:
                s.settimeout(max(deadline - time.monotonic(), 1e-3))
                chunk = s.recv(8 - len(head))
                if not chunk:
                    break
                head += chunk
        except TimeoutError:
            pass
        except OSError as err:
            raise EngineError(f"{what}the connection failed before a greeting "
                              f"({type(err).__name__}: {err})") from None
    if not head:
        raise EngineError(f"{what}something listens there but it is not a Dask scheduler (no "
                          f"greeting within {timeout:g} s); start one with `dask scheduler`")
    if len(head) < 8 or not 0 < struct.unpack("<Q", head)[0] < 2**32:
        raise EngineError(f"{what}something listens there but it is not a Dask scheduler (it "
                          f"said {head!r}); start one with `dask scheduler`")


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


@dataclasses.dataclass(frozen=True)
class _Shared:
    """What a task carries in place of an object :meth:`LocalEngine.share` sent to the
    workers when they started."""

    index: int


_WORKER_SHARED: dict[int, object] = {}


def _start_worker(shared: dict) -> None:
    """A local worker's initializer: the shared objects, once; and Ctrl-C ignored (it reaches
    the whole process group, and the caller alone handles it, stopping the workers, so that
    no worker prints its own traceback)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _WORKER_SHARED.update(shared)


def _with_shared(fn, args):
    """``fn(*args)`` on a worker, each :class:`_Shared` token replaced by its object."""
    return fn(*(_WORKER_SHARED[a.index] if isinstance(a, _Shared) else a for a in args))


class _Task:
    """A task given to workers: what it runs, so that it can be sent again if its worker is
    lost, and the future of its latest try (whose ``result()`` is the task's)."""

    __slots__ = ("args", "fn", "future", "tries")

    def __init__(self, fn, args, future):
        self.fn, self.args, self.future, self.tries = fn, args, future, 1

    def again(self, what: str) -> None:
        """Count one more try, refused beyond ``RETRIES`` sendings again (:func:`_lost`)."""
        self.tries += 1
        if self.tries > RETRIES + 1:
            raise _lost(what, RETRIES + 1)

    def result(self):
        return self.future.result()

    def done(self) -> bool:
        return self.future.done()


def _lost(what: str, tries: int) -> EngineError:
    return EngineError(f"{what} {tries} times over one task; what finished is kept (run again "
                       "to go on)")


class _Deferred(cf.Future):
    """A task of ``LocalEngine`` with one job: run in this process when waited for, one at a
    time in the order submitted (so that each result is handled, and written, before the next
    task starts, as it would be with workers)."""

    def __init__(self, fn, args):
        super().__init__()
        self._task = (fn, args)

    def run(self) -> None:
        fn, args = self._task
        self._task = None
        try:
            self.set_result(fn(*args))
        except Exception as err:  # re-raised by result(), as from a worker
            self.set_exception(err)


_MAIN_LOCK = threading.Lock()
_MAIN_HIDDEN = [0, None]  # how many callers are inside _main_not_rerun, and what they hid
_MISSING = object()


@contextlib.contextmanager
def _main_not_rerun():
    """Workers that start meanwhile do not run the main script again. multiprocessing runs
    the main module's top level in every worker it starts (as ``__mp_main__``, by its path,
    or by its name when it was run with ``-m``): a script that calls ``modalrub.Case.run``
    without an ``if __name__ == "__main__":`` guard would run again in each, and code read
    from stdin cannot be found there. The tasks need only the package's modules, so the main
    module's ``__file__`` and ``__spec__`` are hidden meanwhile (once for every thread inside,
    restored when the last leaves). A worker that a Dask nanny restarts later, after a crash,
    still runs it: guard a script that starts a study."""
    main = sys.modules.get("__main__")
    if main is None:
        yield
        return
    with _MAIN_LOCK:
        if _MAIN_HIDDEN[0] == 0:
            hidden = {k: main.__dict__.pop(k, _MISSING) for k in ("__file__", "__spec__")}
            main.__spec__ = None  # multiprocessing reads it; None: no module name
            _MAIN_HIDDEN[1] = hidden
        _MAIN_HIDDEN[0] += 1
    try:
        yield
    finally:
        with _MAIN_LOCK:
            _MAIN_HIDDEN[0] -= 1
            if _MAIN_HIDDEN[0] == 0:
                for k, v in _MAIN_HIDDEN[1].items():
                    if v is _MISSING:
                        main.__dict__.pop(k, None)
                    else:
                        main.__dict__[k] = v
                _MAIN_HIDDEN[1] = None


class LocalEngine:
    """Tasks in this process (``jobs`` = 1) or in ``jobs`` worker processes of this machine."""

    name = "local"

    def __init__(self, jobs: int = 1):
        self.jobs = max(1, min(int(jobs), os.cpu_count() or 1))
        self._pool = None  # started at the first task
        self._shared: dict[int, object] = {}
        self._order = 0

    @property
    def workers(self) -> int:
        return self.jobs

    def share(self, obj):
        """Before the workers start, ``obj`` goes to each of them once, when it starts (a
        task then carries a small token, not the object); after, with every task."""
        if self.jobs == 1 or self._pool is not None:
            return obj
        token = _Shared(len(self._shared))
        self._shared[token.index] = obj
        return token

    def submit(self, fn, *args):
        if self.jobs == 1:
            self._order += 1
            fut = _Deferred(fn, args)
            fut.order = self._order
            return fut
        return _Task(fn, args, self._send(fn, args))

    def _send(self, fn, args):
        if self._pool is None:
            self._pool = cf.ProcessPoolExecutor(
                max_workers=self.jobs, mp_context=multiprocessing.get_context("forkserver"),
                initializer=_start_worker, initargs=(self._shared,))
        try:
            with _main_not_rerun():  # a submit may start a worker
                if any(isinstance(a, _Shared) for a in args):
                    return self._pool.submit(_with_shared, fn, args)
                return self._pool.submit(fn, *args)
        except BrokenProcessPool as err:  # it broke while idle: wait_any starts a new one
            broken = cf.Future()
            broken.set_exception(err)
            return broken

    def wait_any(self, futures):
        futures = list(futures)
        if self.jobs == 1:
            done = {f for f in futures if f.done()}
            if not done:
                first = min(futures, key=lambda f: f.order)
                first.run()
                done = {first}
            return done
        while True:
            done, _ = cf.wait([t.future for t in futures], return_when=cf.FIRST_COMPLETED)
            broken = any(not f.cancelled() and isinstance(f.exception(), BrokenProcessPool)
                         for f in done)
            if not broken:
                return {t for t in futures if t.future in done}
            # a worker died (killed by the system: out of memory, a signal): the pool is
            # broken, every task it held fails; a new pool runs them again
            if self._pool is not None:
                self._pool.shutdown(wait=True, cancel_futures=True)
                self._pool = None
            for t in futures:
                f = t.future
                if f.cancelled() or isinstance(f.exception(), BrokenProcessPool):
                    t.again("a local worker process died (killed by a signal or by the "
                            "system, out of memory?)")
                    t.future = self._send(t.fn, t.args)

    def close(self, *, abort: bool = False) -> None:
        """Stop the workers: once their tasks are done, or (``abort``: Ctrl-C) now."""
        if self._pool is not None:
            if abort:  # the running tasks are not waited for: their workers are stopped
                workers = list((getattr(self._pool, "_processes", None) or {}).values())
                # a task half-written into a stopped worker's pipe would block the pool's
                # feeder thread, and the interpreter's exit waits for it: not joined
                queue = getattr(self._pool, "_call_queue", None)
                if queue is not None:
                    queue.cancel_join_thread()
                self._pool.shutdown(wait=False, cancel_futures=True)
                for p in workers:
                    p.terminate()
                for p in workers:
                    p.join(timeout=5)
            else:
                self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, kind, *exc):
        self.close(abort=kind is not None and issubclass(kind, KeyboardInterrupt))


class _Scattered:
    """An object :meth:`DaskEngine.share` scattered: the object (to scatter again) and its
    future on the cluster."""

    __slots__ = ("future", "obj")

    def __init__(self, obj, future):
        self.obj, self.future = obj, future


class _DaskTask(_Task):
    """A task on Dask. A finished task's result lives on its worker until fetched: lost
    with it (and not recomputed by Dask when its shared input went too), the task is sent
    again. A task whose workers kept dying under it (Dask's ``KilledWorker``, after its
    ``allowed-failures``) is the engine's failure, not the run's."""

    __slots__ = ("engine",)

    def __init__(self, fn, args, future, engine):
        super().__init__(fn, args, future)
        self.engine = engine

    def result(self):
        import distributed

        while True:
            try:
                return self.future.result()
            except distributed.client.FutureCancelledError:
                self.engine._recover([self])
            except distributed.KilledWorker as err:
                raise EngineError(f"Dask: the workers running a task died each time ({err});"
                                  " what finished is kept (run again to go on)") from None


class DaskEngine:
    """Tasks on a Dask distributed cluster: the scheduler at ``address``, or, without one, a
    ``LocalCluster`` of ``jobs`` single-threaded worker processes (no dashboard).

    An address where no scheduler answers within ``CONNECT_TIMEOUT`` seconds, or a scheduler
    without a worker after ``WORKER_TIMEOUT`` seconds, raises :class:`EngineError` naming it.
    """

    name = "dask"

    def __init__(self, address: str | None = None, jobs: int = 1, *,
                 connect_timeout: float = CONNECT_TIMEOUT,
                 worker_timeout: float = WORKER_TIMEOUT):
        try:
            import distributed
        except ImportError as err:  # pragma: no cover - a dependency of the project
            raise EngineError(f"Dask distributed is not installed ({err}); tools/setup.sh "
                              "installs it") from None
        self.address = address
        self._cluster = None
        self._scattered: list[_Scattered] = []
        self.worker_timeout = worker_timeout
        # the cluster's and the client's own chatter (reconnection attempts, worker start-up,
        # lost workers and data) is not the run's: what ends a run reaches the caller as an
        # exception
        for name in list(logging.root.manager.loggerDict):  # Dask sets some one by one
            if name.partition(".")[0] in ("distributed", "tornado"):
                logging.getLogger(name).setLevel(logging.CRITICAL)
        start = time.perf_counter()
        if address is None:
            with warnings.catch_warnings():
                # the scheduler's HTTP routes (health, metrics) move to a free port when 8787
                # is taken, and say so: not the run's business
                warnings.filterwarnings("ignore", message="Port .* is already in use")
                # its processes inherit SIGINT ignored: Ctrl-C reaches the whole process
                # group, and this process alone handles it (closing the cluster), so that no
                # nanny or worker prints a traceback of its own
                previous = signal.signal(signal.SIGINT, signal.SIG_IGN) \
                    if _main_thread() else None
                try:
                    with _main_not_rerun():  # the nannies start their workers here
                        self._cluster = distributed.LocalCluster(
                            n_workers=max(1, int(jobs)), threads_per_worker=1,
                            processes=True, host="127.0.0.1", dashboard_address=None,
                            # a task's error reaches the caller, which names it: not the
                            # workers' dumps of it too
                            silence_logs=logging.CRITICAL, memory_limit=0)
                finally:
                    if previous is not None:
                        signal.signal(signal.SIGINT, previous)
            self.client = distributed.Client(self._cluster)
        else:
            _greets(address, connect_timeout)
            try:
                self.client = distributed.Client(address, timeout=connect_timeout)
            except ValueError as err:  # not an address Dask can reach (its scheme)
                raise EngineError(f"--scheduler {address}: not a Dask scheduler's address "
                                  f"({str(err).splitlines()[0]}); expected tcp://HOST:PORT, as "
                                  "`dask scheduler` prints it") from None
            except (OSError, TimeoutError) as err:
                raise EngineError(f"--scheduler {address}: no Dask scheduler answers there "
                                  f"within {connect_timeout:g} s ({type(err).__name__}: "
                                  f"{str(err).splitlines()[0] if str(err) else 'no reply'}); "
                                  "start one with `dask scheduler` and its workers with "
                                  "`dask worker ADDRESS`") from None
            try:
                self.client.wait_for_workers(1, timeout=worker_timeout)
            except (TimeoutError, OSError):
                self.client.close()
                raise EngineError(f"--scheduler {address}: the scheduler has no worker after "
                                  f"{worker_timeout:g} s (start some with `dask worker "
                                  f"{address}`)") from None
        self.startup_seconds = time.perf_counter() - start

    @property
    def workers(self) -> int:
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def share(self, obj):
        """``obj`` on every worker (scattered); scattered again if every copy is lost."""
        shared = _Scattered(obj, self.client.scatter(obj, broadcast=True, hash=False))
        self._scattered.append(shared)
        return shared

    def submit(self, fn, *args):
        return _DaskTask(fn, args, self._send(fn, args), self)

    def _send(self, fn, args):
        args = [a.future if isinstance(a, _Scattered) else a for a in args]
        return self.client.submit(fn, *args, pure=False)

    def wait_any(self, futures):
        import distributed

        futures = list(futures)
        alone = None  # since when the cluster has had no worker, while waiting
        while True:
            with contextlib.suppress(distributed.client.FuturesCancelledError, TimeoutError):
                distributed.wait([t.future for t in futures], return_when="FIRST_COMPLETED",
                                 timeout=1.0)
            status = {t: t.future.status for t in futures}  # read once: it moves
            lost = [t for t in futures if status[t] == "cancelled"]
            if lost:
                self._recover(lost)
                continue
            done = {t for t in futures if status[t] != "pending"}
            if done:
                return done
            # nothing finished: a task that lost no input waits in the scheduler for a
            # worker for ever, so the engine watches that there is one
            if self.client.status != "running":
                raise self._gone()
            if self.client.scheduler_info().get("workers"):
                alone = None
            elif alone is None:
                alone = time.monotonic()
            elif time.monotonic() - alone > self.worker_timeout:
                raise self._lonely()

    def _where(self) -> str:
        return f"the scheduler at {self.address}" if self.address else "the local cluster"

    def _gone(self) -> EngineError:
        return EngineError(f"{self._where()} stopped answering (the connection to it is "
                           "lost); what finished is kept (run again to go on)")

    def _lonely(self) -> EngineError:
        return EngineError(f"{self._where()} has had no worker for {self.worker_timeout:g} s; "
                           "what finished is kept (run again to go on)")

    def _recover(self, lost) -> None:
        """Send the tasks of lost workers again (Dask itself reruns those whose inputs
        survive: these are the ones whose shared input was lost with every copy of it)."""
        if self.client.status != "running":
            raise self._gone()
        for t in lost:
            t.again(f"{self._where()} lost the workers running a task")
        try:
            self.client.wait_for_workers(1, timeout=self.worker_timeout)
        except (TimeoutError, OSError):
            raise self._lonely() from None
        for shared in self._scattered:
            if shared.future.status != "finished":
                shared.future = self.client.scatter(shared.obj, broadcast=True, hash=False)
        for t in lost:
            t.future = self._send(t.fn, t.args)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.client.close()
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close()
            self._cluster = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def open_engine(*, scheduler: str | None = None, jobs: int = 1):
    """The engine for a study: Dask at ``scheduler``, else a Dask LocalCluster of ``jobs``
    workers."""
    return DaskEngine(scheduler, jobs)
