"""The distributed engine: a real ``dask scheduler`` and two ``dask worker`` processes on
127.0.0.1 (ephemeral ports, no dashboard), a sweep and a small study sent to them with
``modalrub run --scheduler``, against the same case run on this machine (the sweep on local
processes, the study on a LocalCluster): the results are the same, number for number.
"""

import json
import re
import shutil
import time
from pathlib import Path

import pytest

from modalrub.cli import main
from tests import cluster
from tests.casefiles import CHEAP

CASE = CHEAP + """
[study.grid]
"contact.friction" = [0.1, 0.5]
"""


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """The address of a scheduler with two single-threaded workers, all separate processes,
    killed at teardown."""
    tmp = tmp_path_factory.mktemp("dask")
    with open(tmp / "cluster.log", "w") as log:
        address, procs = cluster.start(tmp, 2, log=log)
        try:
            yield address
        finally:
            cluster.stop(procs)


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


def test_a_study_whose_scheduler_dies_ends_in_one_line_and_resumes(tmp_path, capsys):
    # before: 46 lines and two Dask tracebacks
    import threading

    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "case.toml").write_text(CASE.replace("revolutions = 2.0",
                                                            "revolutions = 6.0"))
    address, procs = cluster.start(tmp_path, 1)
    points = tmp_path / "c" / "out" / "points"

    def kill_at_the_first_run():
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline:
            if any(points.glob("run-*/point.json")):
                procs[0].kill()
                return
            time.sleep(0.02)

    killer = threading.Thread(target=kill_at_the_first_run, daemon=True)
    try:
        assert main(["run", str(tmp_path / "c"), "--until", "study", "--jobs", "1",
                     "--scheduler", address]) == 0  # the sweep and the study's structure
        capsys.readouterr()
        shutil.rmtree(points)  # the study again, from nothing, on the cluster
        (tmp_path / "c" / "out" / "map.json").unlink()
        killer.start()
        assert main(["run", str(tmp_path / "c"), "--until", "study", "--scheduler",
                     address, "--set", "contact.friction=0.1,0.5"]) == 1
    finally:
        cluster.stop(procs)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if "Traceback" in ln or "stopped answering" in ln]
    assert len(lines) == 1 and re.search(
        rf"the scheduler at {address} stopped answering \(the connection to it is lost\); "
        r"what finished is kept \(run again to go on\)", lines[0]), err
    assert not (tmp_path / "c" / "out" / "map.json").exists()
    kept = len(list(points.glob("run-*/point.json")))
    assert 1 <= kept < 6
    # on this machine it goes on from what the cluster finished
    assert main(["run", str(tmp_path / "c"), "--until", "study", "--jobs", "1"]) == 0
    study = _summary(tmp_path / "c")["study"]
    assert (study["computed"], study["cached"]) == (6 - kept, kept)
