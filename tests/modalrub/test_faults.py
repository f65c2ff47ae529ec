"""Faults: damaged bookkeeping, copied cases, odd case paths, failing stages, the environment.

Each test stands for a class of faults: the driver never trusts what it cannot read, and every
failure is one line naming the file, the key or the path.
"""

import errno
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from contact.engine import EngineError
from modalrub import driver, taskdb
from modalrub.errors import CaseError
from modalrub.loading import load_case
from rom.files import DamagedFileError

from . import fake_stages

HERE = Path(__file__).resolve().parent


def _modalrub(*args):
    return subprocess.run([sys.executable, "-m", "modalrub.cli", *args], capture_output=True,
                          text=True, timeout=120)


def test_junk_task_database_is_rebuilt(case, capsys):
    driver.run_case(case, progress=False)
    (case.out / ".doit.sqlite").write_bytes(b"not a database at all" * 100)
    states = driver.status(case)
    assert {s.state for s in states} == {"stale"}
    assert ".doit.sqlite damaged" in states[0].reasons[0]
    assert driver.run_case(case, progress=False) == 0  # --force would not be needed
    assert "is damaged" in capsys.readouterr().out
    assert fake_stages.runs(case)[4:] == list(fake_stages.NAMES)
    assert set(fake_stages.states(case).values()) == {"up to date"}


@pytest.mark.parametrize("damage", ["junk", "deleted"])
def test_damaged_stage_record_is_stale_and_rerun(case, damage):
    driver.run_case(case, progress=False)
    record = case.out / ".stages" / "rom.json"
    if damage == "junk":
        record.write_text("{not json")
    else:
        record.unlink()
    assert fake_stages.states(case)["rom"] == "stale"
    why = "modified" if damage == "junk" else "missing"
    assert f"bookkeeping {why}: .stages/rom.json" in driver.status(case)[1].reasons
    assert driver.run_case(case, progress=False) == 0
    assert fake_stages.runs(case)[4:] == ["rom"]  # same output again: the cascade stops
    summary = json.loads(driver.summary_path(case).read_text())
    assert summary["rom_done"] and set(summary["stages"].values()) == {"up to date"}


def test_copied_case_keeps_its_records_and_checks_its_own_files(case, tmp_path):
    driver.run_case(case, progress=False)
    copy = tmp_path / "copy"
    shutil.copytree(case.directory, copy)
    moved = load_case(copy)
    assert set(fake_stages.states(moved).values()) == {"up to date"}
    (copy / "out" / "modes.txt").write_text("damaged\n")  # the copy's, not the original's
    assert fake_stages.states(moved)["modes"] == "stale"
    assert set(fake_stages.states(case).values()) == {"up to date"}
    assert driver.run_case(moved, progress=False) == 0
    assert set(fake_stages.states(moved).values()) == {"up to date"}
    assert (copy / "out" / "modes.txt").read_text().startswith("modes:")


def test_junk_summary_is_one_line_naming_it(case):
    driver.run_case(case, progress=False)
    driver.summary_path(case).write_text('{"frequencies":')
    res = _modalrub("show", str(case.directory))
    assert res.returncode == 1
    assert res.stderr.strip().splitlines() == [
        f"modalrub: {driver.summary_path(case)}: not a readable summary (Expecting value: "
        f"line 1 column 16 (char 15)); modalrub run {case.directory} rewrites it"]


def test_odd_case_paths_are_refused_before_anything_is_read(tmp_path):
    fifo = tmp_path / "fifo" / "case.toml"
    fifo.parent.mkdir()
    os.mkfifo(fifo)
    other = tmp_path / "notes.txt"
    other.write_text("")  # valid TOML, but not a case: no out/ beside it
    for path, words in (("/dev/null", "not a regular file"), (str(fifo), "not a regular file"),
                        ("/dev/zero", "not a regular file"),
                        (str(other), "expected a file named case.toml")):
        for command in ("run", "clean", "status"):
            res = _modalrub(command, path)
            assert res.returncode == 2, (command, path, res.stderr)
            assert res.stderr.strip() == f"modalrub: {path}: {words}" + (
                " (a case is a directory holding case.toml)" if "regular" in words else
                " (a case is a directory holding case.toml; its results go to out/ beside it)")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fifo", "notes.txt"]


def test_clean_refuses_an_out_it_did_not_make(tmp_path):
    d = tmp_path / "c"
    (d / "out").mkdir(parents=True)
    (d / "case.toml").write_text("")
    (d / "out" / "precious.dat").write_text("x")
    with pytest.raises(ValueError, match="not made by modalrub"):
        driver.clean(load_case(d))
    assert (d / "out" / "precious.dat").exists()


def _failing(error):
    stages = list(fake_stages.STAGES)

    def run(case, *, jobs=1, progress=False):
        raise error

    stages[2] = stages[2].__class__(**{**stages[2].__dict__, "run": run})
    return stages


@pytest.mark.parametrize("error, code, line", [
    (OSError(errno.ENOSPC, "No space left on device"), 1,
     "demo: simulate: {out}: No space left on device"),
    (CaseError("demo/case.toml", "time.step", "expected less"), 2,
     "demo: simulate: demo/case.toml: time.step: expected less"),
    (IndexError("index 0 is out of bounds"), 1,
     "demo: simulate: internal error: IndexError: index 0 is out of bounds (at "
     "tests/modalrub/test_faults.py:"),
    (ValueError("operands could not be broadcast together"), 1,
     "demo: simulate: internal error: ValueError: operands could not be broadcast together (at "
     "tests/modalrub/test_faults.py:"),
    (DamagedFileError("out/rom.npz: not a readable modal interface file"), 1,
     "demo: simulate: out/rom.npz: not a readable modal interface file"),
    (EngineError("--scheduler tcp://h:1: no Dask scheduler answers there"), 1,
     "demo: simulate: --scheduler tcp://h:1: no Dask scheduler answers there"),
])
def test_a_failing_stage_is_one_line_and_leaves_nothing_finished(case, monkeypatch, capsys,
                                                                 error, code, line):
    monkeypatch.setattr(driver, "stages_for", lambda c: _failing(error))
    monkeypatch.delenv("MODALRUB_TRACEBACK", raising=False)
    assert driver.run_case(case, progress=False) == code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("modalrub: " + line.format(out=case.out))
    assert fake_stages.states(case) == {"modes": "up to date", "rom": "up to date",
                             "simulate": "missing", "report": "missing"}


def test_simulation_file_keeps_values_beyond_float32(tmp_path):
    import numpy as np

    from contact.encoding import SimulationResult, read_simulation, write_simulation

    n, nb = 5, 3
    gap = np.full((n, nb), 0.01)
    gap[-1, 0] = 5.8e290  # a pulse of 1e300 N: float32 would store inf
    run = SimulationResult(omega=330.0, time=np.arange(n) * 1e-3, q=np.zeros((n, 4)),
                           gap=gap, normal_force=np.zeros((n, nb)),
                           blade_angles=np.arange(nb) * 2.0, friction=0.1, step=1e-6,
                           method="lagrange", model="beam", motion="divergent",
                           status="diverged")
    write_simulation(tmp_path / "s.npz", run)
    back = read_simulation(tmp_path / "s.npz")
    assert np.isfinite(back.gap).all() and back.gap[-1, 0] == 5.8e290
    assert np.load(tmp_path / "s.npz")["normal_force"].dtype == np.float32  # still compact


def test_a_step_longer_than_the_pulse_keeps_the_pulse():
    from contact.plan import time_step
    from contact.sweep import run_speed
    from modalrub.loading import parse_case
    from modalrub.stages import _modes_beam, simulate
    from rom import build_interface

    case = parse_case("[rom]\nbasis = 'pair'\n[time]\nrevolutions = 3.0\n")
    disk, casing = _modes_beam.compute(case)
    face = build_interface(disk, casing, basis="pair")
    settings = simulate.settings(case)
    fine = time_step(face, settings, 330.0)
    peaks = {}
    for h in (fine, 2.5 * case.excitation.pulse_duration):
        run = run_speed(face, settings, 330.0, step=h)
        peaks[h] = run.stats["max_amplitude_casing"]
    # the pulse drives the casing to about pulse_reach clearances whatever the step
    assert peaks[fine] > case.contact.clearance
    assert peaks[fine] / 2 < peaks[2.5e-4] < 2 * peaks[fine]


def _other_user(case: Path):
    """(command prefix, cleanup) running as a user who cannot write the case directory."""
    if os.getuid() != 0:
        dirs = [case, *(p for p in case.rglob("*") if p.is_dir())]
        for d in dirs:
            os.chmod(d, 0o555)
        return [], lambda: [os.chmod(d, 0o755) for d in dirs]
    if shutil.which("setpriv") is None:
        pytest.skip("running as root without setpriv")
    prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", "env",
              "HOME=/nonexistent"]
    # the other user must be able to run this interpreter and import the project (a checkout
    # inside a private directory, such as a fresh mktemp -d, is closed to it)
    probe = subprocess.run([*prefix, sys.executable, "-c", "import modalrub.cli"],
                           capture_output=True, text=True, timeout=120, cwd="/")
    if probe.returncode != 0:
        pytest.skip("another user cannot run this checkout's interpreter: "
                    + (probe.stderr.strip().splitlines() or ["?"])[-1])
    return prefix, lambda: None


@pytest.mark.slow
def test_a_read_only_case_answers_status_and_show(tmp_path):
    # a directory other users can enter (pytest's tmp_path is private to its owner)
    root = Path(tempfile.mkdtemp(prefix="modalrub-ro-"))
    try:
        case = root / "c"
        case.mkdir()
        (case / "case.toml").write_text(
            "[study]\nspeeds = [330.0]\n[time]\nrevolutions = 2.0\n"
            "[outputs]\nanimations = false\nmode_shapes = false\nhistories = 1\n")
        assert _modalrub("run", str(case)).returncode == 0
        os.chmod(root, 0o755)
        for p in [case, *case.rglob("*")]:
            os.chmod(p, 0o755 if p.is_dir() else 0o644)
        prefix, restore = _other_user(case)
        try:
            env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
            def as_other(*args):  # noqa: E306
                return subprocess.run([*prefix, sys.executable, "-m", "modalrub.cli", *args],
                                      capture_output=True, text=True, timeout=300, env=env,
                                      cwd="/")
            status = as_other("status", str(case))
            assert status.returncode == 0, status.stderr
            assert status.stdout.count("up to date") == 4
            show = as_other("show", str(case))
            assert show.returncode == 0 and "330.00" in show.stdout, show.stderr
            run = as_other("run", str(case))
            assert run.returncode == 0 and run.stdout.count("(up to date)") == 4, run.stderr
            for command in ("clean", "run --force"):
                res = as_other(*command.split(), str(case))
                assert res.returncode == 1 and len(res.stderr.strip().splitlines()) == 1, \
                    res.stderr
                assert "Traceback" not in res.stderr
        finally:
            restore()
    finally:
        shutil.rmtree(root)


@pytest.mark.slow
def test_a_user_who_cannot_write_the_installation_compiles_the_kernels(tmp_path):
    # numba's cache=True writes beside the source (contact/__pycache__); a user who cannot
    # write there, nor has a home, still compiles: importing contact points the cache at a
    # private writable directory (contact/_numba_cache.py)
    if os.getuid() != 0:
        pytest.skip("needs root to run as another user")
    prefix, _ = _other_user(tmp_path)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    code = ("import os, contact.fields as k; print(k.hermite(0.5)[0]); "
            "print(os.environ['NUMBA_CACHE_DIR'])")
    res = subprocess.run([*prefix, sys.executable, "-c", code], capture_output=True,
                         text=True, timeout=300, env=env, cwd="/")
    assert res.returncode == 0, res.stderr
    value, cache = res.stdout.split()
    assert float(value) == 0.5  # H1(1/2) = 1 - 3/4 + 2/8 (the Hermite rule)
    assert not cache.startswith(str(HERE.parents[1]))  # not inside the source tree


def test_a_summary_with_a_bad_key_is_one_line_and_the_other_cases_are_shown(tmp_path, capsys):
    # a summary.json that parses but holds a key of the wrong type or none (a hand edit, an
    # older or foreign writer) is named with its key, exit 1; it was an internal error, and it
    # stopped the cases after it
    from modalrub.cli import main

    row = {"omega": 330.0, "motion": "sustained", "contact_fraction": 0.5,
           "confidence": "high", "tail_amplitude": 0.01, "revolutions": 200.0}
    good = {"sweep": [row], "critical_speed_numerical": 330.0,
            "run_settings": {"method": "lagrange", "friction": 0.1}}
    # a map's keys, as modalrub.stages.study writes them (what show and map_csv read)
    study = {"keys": ["contact.friction"], "combinations": 1, "runs": 1,
             "equivalent_runs": 1, "computed": 1, "cached": 0, "engine": "local",
             "speed_unit": "rad/s", "adaptive": False, "refine_tolerance": 1.0}
    point = {"contact.friction": 0.1, "omega": 330.0, "motion": "sustained",
             "contact_fraction": 0.5, "tail_amplitude": 0.01, "confidence": "high",
             "critical_speed_analytic": 343.6, "reason": "", "point": "run-0"}
    damaged = {'sweep[0].motion: expected one of damped, sustained, divergent, '
               'permanent_contact, got "wobbly"': {"sweep": [dict(row, motion="wobbly")]},
               'sweep[0].omega: expected a number, got "330"':
                   {"sweep": [dict(row, omega="330")]},
               "sweep[0].confidence: missing":
                   {"sweep": [{k: v for k, v in row.items() if k != "confidence"}]},
               "sweep: expected a list of rows, got 5": {"sweep": 5},
               "verdicts: expected an object, got 3": dict(good, verdicts=3),
               "verdicts.route: expected one of unchecked, direct, checked, got \"sideways\"":
                   dict(good, verdicts={"route": "sideways"}),
               "basis.modes: missing": dict(good, basis={"name": "pair"}),
               'map[0].motion: expected one of damped, sustained, divergent, '
               'permanent_contact, got "wobbly"': dict(good, study=study, map=[
                   dict(point, motion="wobbly")]),
               "map[0].contact.friction: missing": dict(good, study=study, map=[
                   {k: v for k, v in point.items() if k != "contact.friction"}]),
               "study.runs: missing": dict(good, study={k: v for k, v in study.items()
                                                        if k != "runs"}, map=[point]),
               # a stage said up to date without its part (a summary cut by hand)
               "sweep: missing, while its stage simulate is up to date":
                   {"stages": {"simulate": "up to date"}},
               "study: missing beside the map": dict(good, map=[point]),
               'critical_speed_analytic: expected a number, got "a"':
                   {"frequencies": {"casing": {}, "disk": {}}, "critical_speed_analytic": "a",
                    "omega_c": 1.0, "omega_bd": 1.0}}
    dirs = []
    for i, (words, s) in enumerate([(None, good), *damaged.items()]):
        d = tmp_path / f"c{i}"
        (d / "out").mkdir(parents=True)
        (d / "case.toml").write_text("")
        (d / "out" / "summary.json").write_text(json.dumps(s))
        dirs.append((d, words))
    # the damaged ones first: each is said, and the good one after them is still shown
    assert main(["show", *(str(d) for d, _ in dirs[1:] + dirs[:1])]) == 1
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == len(damaged)
    for (d, words), line in zip(dirs[1:], lines, strict=True):
        assert line == f"modalrub: {d / 'out' / 'summary.json'}: {words} (modalrub run " \
            "rewrites it)"
    assert "c0: model beam" in out and "sustained" in out
    assert main(["show", str(dirs[0][0])]) == 0
    # the map's keys as written: shown
    d = tmp_path / "map"
    (d / "out").mkdir(parents=True)
    (d / "case.toml").write_text("")
    (d / "out" / "summary.json").write_text(json.dumps(dict(good, study=study, map=[point])))
    assert main(["show", str(d)]) == 0 and main(["show", "--csv", str(d)]) == 0 and \
        main(["show", "--map-csv", str(d)]) == 0
    assert "map over contact.friction (1 combinations" in capsys.readouterr().out


def test_a_disk_that_fills_during_a_run_is_two_lines_and_the_next_run_goes_on(
        case, monkeypatch, capsys):
    # before: the stage's line, then doit's traceback of its database (sqlite3
    # OperationalError: database or disk is full) and the summary's bare [Errno 28]
    import sqlite3

    full = []
    stages = list(fake_stages.STAGES)
    simulate = stages[2]

    def fills_the_disk(c, *, jobs=1, progress=False):
        full.append(True)
        raise OSError(errno.ENOSPC, "No space left on device")

    class FullConnection:  # the task database's connection, once the disk is full
        def __init__(self, conn):
            self._conn = conn

        def __getattr__(self, name):
            if full and name in ("execute", "executemany", "commit"):
                raise sqlite3.OperationalError("database or disk is full")
            return getattr(self._conn, name)

    real_sqlite, real_atomic = taskdb.TaskDB._sqlite3, driver.atomic_path

    def atomic(path):
        if full:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_atomic(path)

    monkeypatch.setattr(taskdb.TaskDB, "_sqlite3",
                        lambda self, name: FullConnection(real_sqlite(self, name)))
    monkeypatch.setattr(driver, "atomic_path", atomic)
    stages[2] = simulate.__class__(**{**simulate.__dict__, "run": fills_the_disk})
    monkeypatch.setattr(driver, "stages_for", lambda c: stages)
    assert driver.run_case(case, progress=False) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"modalrub: demo: simulate: {case.out}: No space left on device",
        "modalrub: demo: not updated: out/.doit.sqlite (database or disk is full), "
        "out/summary.json (No space left on device); what they do not record runs again "
        "next time"]
    # space again: what was recorded before the disk filled is kept, the rest runs
    full.clear()
    stages[2] = simulate
    assert driver.run_case(case, progress=False) == 0
    assert fake_stages.runs(case)[-2:] == ["simulate", "report"]
    assert fake_stages.runs(case).count("modes") == 1
    assert set(fake_stages.states(case).values()) == {"up to date"}
