"""The distributed engine: a real ``dask scheduler`` and two ``dask worker`` processes on
127.0.0.1 (ephemeral ports, no dashboard), a sweep and a small study sent to them with
``modalrub run --scheduler``, against the same case run on this machine (the sweep on local
processes, the study on a LocalCluster): the results are the same, number for number.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from modalrub.cli import main
from tests.casefiles import CHEAP

DASK = Path(sys.executable).with_name("dask")
CASE = CHEAP + """
[study.grid]
"contact.friction" = [0.1, 0.5]
"""


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """The address of a scheduler with two single-threaded workers, all separate processes,
    killed at teardown."""
    if not DASK.is_file():
        pytest.skip(f"{DASK} not installed (tools/setup.sh installs dask)")
    tmp = tmp_path_factory.mktemp("dask")
    info = tmp / "scheduler.json"
    log = open(tmp / "cluster.log", "w")  # noqa: SIM115 - closed at teardown
    common = dict(stdout=log, stderr=subprocess.STDOUT, start_new_session=True, cwd=tmp)
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--dashboard-address", "127.0.0.1:0",
                               "--scheduler-file", str(info)], **common)]
    try:
        deadline = time.monotonic() + 30
        while not info.is_file() and time.monotonic() < deadline:
            assert procs[0].poll() is None, (tmp / "cluster.log").read_text()
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for i in range(2):
            procs.append(subprocess.Popen(
                [str(DASK), "worker", address, "--nthreads", "1", "--nworkers", "1",
                 "--host", "127.0.0.1", "--no-dashboard", "--death-timeout", "30",
                 "--local-directory", str(tmp / f"worker-{i}"), "--name", f"w{i}"], **common))
        import distributed

        with distributed.Client(address, timeout=10, set_as_default=False) as client:
            client.wait_for_workers(2, timeout=60)
            assert len(client.scheduler_info()["workers"]) == 2
        yield address
    finally:
        _stop(procs)
        log.close()


def _summary(directory: Path) -> dict:
    return json.loads((directory / "out" / "summary.json").read_text())


def test_sweep_and_study_on_a_cluster_equal_the_local_ones(tmp_path, scheduler, capsys):
    remote, local = tmp_path / "remote", tmp_path / "local"
    for d in (remote, local):
        d.mkdir()
        (d / "case.toml").write_text(CASE)
    assert main(["run", str(remote), "--until", "study", "--scheduler", scheduler]) == 0
    assert main(["run", str(local), "--until", "study", "--jobs", "2"]) == 0
    err = capsys.readouterr().err
    assert f"dask ({scheduler}, 2 workers)" in err and "dask (LocalCluster, 2 workers)" in err
    a, b = _summary(remote), _summary(local)
    assert a["stages"] == b["stages"] == {"modes": "up to date", "rom": "up to date",
                                          "simulate": "up to date", "study": "up to date",
                                          "report": "missing"}
    # the sweep of the case's own keys: every number of every speed
    assert len(a["sweep"]) == 3 and a["sweep"] == b["sweep"]
    # the study: 2 friction values x 3 speeds, the same runs (same content addresses)
    assert [(r["contact.friction"], r["omega"]) for r in a["map"]] == [
        (mu, w) for mu in (0.1, 0.5) for w in (320.0, 340.0, 360.0)]
    assert a["map"] == b["map"]
    assert a["study"]["computed"] == b["study"]["computed"] == 6
    # the files came back from the workers: the run files are the same bytes
    for r in a["map"]:
        name = Path("out") / "points" / f"run-{r['point']}" / "speed.npz"
        assert (remote / name).read_bytes() == (local / name).read_bytes()
    for f in ("speed-000.npz", "speed-001.npz", "speed-002.npz"):
        assert (remote / "out" / "sim" / f).read_bytes() == (local / "out" / "sim" / f).read_bytes()
    # an interrupted study (points finished but one, no map yet) resumes on the cluster
    shutil.rmtree(remote / "out" / "points" / f"run-{a['map'][4]['point']}")
    (remote / "out" / "map.json").unlink()
    assert main(["run", str(remote), "--until", "study", "--scheduler", scheduler,
                 "--set", "contact.friction=0.1,0.5"]) == 0
    again = _summary(remote)["study"]
    assert (again["computed"], again["cached"]) == (1, 5)
    assert _summary(remote)["map"] == b["map"]


def test_unreachable_scheduler_is_one_line_in_seconds(tmp_path, capsys):
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "case.toml").write_text(CASE)
    start = time.monotonic()
    # port 9 (discard) on the loopback: nothing listens there
    assert main(["run", str(tmp_path / "c"), "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert time.monotonic() - start < 15
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(
        "modalrub: --scheduler tcp://127.0.0.1:9: no Dask scheduler answers there within 5 s")
    assert sorted(p.name for p in (tmp_path / "c").iterdir()) == ["case.toml"]


@pytest.mark.parametrize("greeting, words", [
    (None, "something listens there but it is not a Dask scheduler (no greeting within 1 s)"),
    (b"SSH-2.0-OpenSSH_9.2\r\n", "something listens there but it is not a Dask scheduler "
                                 "(it said b'SSH-2.0-')"),
])
def test_a_listener_that_is_not_a_scheduler_is_refused_in_seconds(greeting, words):
    # an HTTP server (silent until asked) or another service accepts the connection, and
    # Dask's client waited for its handshake for ever (killed at 135 s)
    import socket
    import threading

    from contact.engine import DaskEngine, EngineError

    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]

    def serve():
        conn, _ = server.accept()
        if greeting:
            conn.sendall(greeting)
        time.sleep(3)
        conn.close()

    threading.Thread(target=serve, daemon=True).start()
    start = time.monotonic()
    with pytest.raises(EngineError, match=re.escape(f"--scheduler tcp://127.0.0.1:{port}: "
                                                    f"{words}")):
        DaskEngine(f"tcp://127.0.0.1:{port}", connect_timeout=1.0)
    assert time.monotonic() - start < 3
    server.close()
