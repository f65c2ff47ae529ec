"""A Dask cluster of separate processes on 127.0.0.1 for the tests (ephemeral ports, no
dashboard): ``dask scheduler`` and ``dask worker`` processes, each in its own session, with
this checkout on their path (the tasks are this project's, and some the tests')."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

DASK = Path(sys.executable).with_name("dask")
ROOT = Path(__file__).resolve().parents[1]


def start(tmp: Path, workers: int = 2, *, nanny: bool = True, log=subprocess.DEVNULL):
    """``(address, [scheduler, worker, ...])``, once the scheduler has its workers; the
    caller stops them with :func:`stop`."""
    if not DASK.is_file():
        pytest.skip(f"{DASK} not installed (tools/setup.sh installs dask)")
    info = tmp / "scheduler.json"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p)}
    common = dict(stdout=log, stderr=subprocess.STDOUT, start_new_session=True, cwd=tmp,
                  env=env)
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--dashboard-address", "127.0.0.1:0",
                               "--scheduler-file", str(info)], **common)]
    try:
        deadline = time.monotonic() + 30
        while not info.is_file() and time.monotonic() < deadline:
            assert procs[0].poll() is None, "the scheduler stopped"
            time.sleep(0.1)
        time.sleep(0.2)  # written whole
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for i in range(workers):
            procs.append(subprocess.Popen(
                [str(DASK), "worker", address, "--nthreads", "1", "--nworkers", "1",
                 "--host", "127.0.0.1", "--no-dashboard", "--death-timeout", "30",
                 *([] if nanny else ["--no-nanny"]),
                 "--local-directory", str(tmp / f"worker-{i}"), "--name", f"w{i}"], **common))
        import distributed

        with distributed.Client(address, timeout=10, set_as_default=False) as client:
            client.wait_for_workers(workers, timeout=60)
            assert len(client.scheduler_info()["workers"]) == workers
    except BaseException:
        stop(procs)
        raise
    return address, procs


def stop(procs) -> None:
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
