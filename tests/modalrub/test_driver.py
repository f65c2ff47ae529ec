"""The make-style driver: up to date by content, exact reruns, interrupted runs."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from modalrub import driver
from modalrub.loading import load_case

from . import fake_stages

HERE = Path(__file__).resolve().parent


def test_status_before_and_after_run(case):
    assert set(fake_stages.states(case).values()) == {"missing"}
    assert driver.run_case(case, progress=False) == 0
    assert set(fake_stages.states(case).values()) == {"up to date"}
    assert fake_stages.runs(case) == list(fake_stages.NAMES)
    summary = json.loads(driver.summary_path(case).read_text())
    assert all(summary[f"{n}_done"] for n in fake_stages.NAMES)
    # how each stage ran: its wall time, when, and the package version
    ran = summary["provenance"]
    assert set(ran["stages"]) == set(fake_stages.NAMES)
    assert all(st["seconds"] >= 0 and st["finished"].endswith("+00:00")
               for st in ran["stages"].values())
    assert ran["version"] == "0.1.0"  # pyproject.toml
    import platform
    assert ran["host"] == platform.node()  # the machine that computed it


def test_second_run_does_nothing(case):
    driver.run_case(case, progress=False)
    driver.run_case(case, progress=False)
    assert fake_stages.runs(case) == list(fake_stages.NAMES)


def test_changing_one_key_reruns_exactly_the_stages_that_read_it(case):
    driver.run_case(case, progress=False)
    # contact is read by "rom"; its output changes, so "simulate" and "report" follow
    case.path.write_text("[contact]\nfriction = 0.3\n")
    changed = load_case(case.path)
    states = fake_stages.states(changed)
    assert states["modes"] == "up to date"
    assert states["rom"] == "stale"
    reasons = {s.name: s.reasons for s in driver.status(changed)}
    assert reasons["rom"] == ("case changed: [contact]",)
    driver.run_case(changed, progress=False)
    assert fake_stages.runs(changed)[4:] == ["rom", "simulate", "report"]
    # outputs is read by "report" only, which nothing reads
    changed.path.write_text("[contact]\nfriction = 0.3\n[outputs]\nhistories = 1\n")
    again = load_case(changed.path)
    driver.run_case(again, progress=False)
    assert fake_stages.runs(again)[7:] == ["report"]


def test_same_content_stops_the_cascade(case):
    driver.run_case(case, progress=False)
    first = fake_stages.runs(case)
    # touching a file without changing its content is not a change
    target = case.out / "modes.txt"
    os.utime(target, (time.time() + 100, time.time() + 100))
    driver.run_case(case, progress=False)
    assert fake_stages.runs(case) == first


def test_until_and_force(case):
    driver.run_case(case, until="rom", progress=False)
    assert fake_stages.runs(case) == ["modes", "rom"]
    assert fake_stages.states(case)["simulate"] == "missing"
    driver.run_case(case, until="rom", force=True, progress=False)
    assert fake_stages.runs(case) == ["modes", "rom", "modes", "rom"]
    with pytest.raises(ValueError, match="unknown stage"):
        driver.run_case(case, until="mesa", progress=False)


def test_damaged_output_is_not_up_to_date(case):
    driver.run_case(case, progress=False)
    (case.out / "rom.txt").write_text("truncat")
    assert fake_stages.states(case)["rom"] == "stale"
    assert "output modified: rom.txt" in driver.status(case)[1].reasons
    driver.run_case(case, progress=False)
    assert fake_stages.runs(case)[4:] == ["rom"]  # same content again: the cascade stops
    assert (case.out / "rom.txt").read_text().endswith("\n")


def test_summary_holds_only_up_to_date_stages(case):
    driver.run_case(case, progress=False)
    case.path.write_text("[contact]\nfriction = 0.3\n")
    changed = load_case(case.path)
    driver.run_case(changed, until="modes", progress=False)  # rom onwards now stale
    summary = json.loads(driver.summary_path(changed).read_text())
    assert summary["modes_done"] and "rom_done" not in summary
    assert summary["stages"]["rom"] == "stale"


def test_killed_run_leaves_nothing_that_looks_finished(case, tmp_path):
    marker = tmp_path / "started"
    script = ("import sys; sys.path.insert(0, sys.argv[1]); import fake_stages; "
              "fake_stages.install(); from modalrub import driver; "
              "from modalrub.loading import load_case; "
              "sys.exit(driver.run_case(load_case(sys.argv[2]), progress=False))")
    env = dict(os.environ, MODALRUB_TEST_HANG=str(marker))
    proc = subprocess.Popen([sys.executable, "-c", script, str(HERE), str(case.directory)],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not marker.exists():
            assert proc.poll() is None, "the run ended before the stage started"
            assert time.monotonic() < deadline
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        proc.kill()
    # the half-written output never got its final name, and the stage is not up to date;
    # the stages that finished before the kill stay up to date
    assert not (case.out / "simulate.txt").exists()
    assert fake_stages.states(case) == {"modes": "up to date", "rom": "up to date",
                             "simulate": "missing", "report": "missing"}
    assert driver.run_case(case, progress=False) == 0
    assert fake_stages.runs(case) == ["modes", "rom", "simulate", "simulate", "report"]
    assert set(fake_stages.states(case).values()) == {"up to date"}
    assert not list(case.out.rglob("*.tmp"))  # the killed run's temporary is cleared
    text = (case.out / "simulate.txt").read_text()
    assert text.count("\n") == 3 and text.startswith("modes:")


def test_failing_stage_writes_nothing_and_says_why(case, monkeypatch, capsys):
    from modalrub.stages import StageNotImplemented

    def broken(case, *, jobs=1, progress=False):
        raise StageNotImplemented("the rom stage is not implemented yet")

    stages = list(fake_stages.STAGES)
    stages[1] = stages[1].__class__(**{**stages[1].__dict__, "run": broken})
    monkeypatch.setattr(driver, "stages_for", lambda case: stages)
    assert driver.run_case(case, progress=False) == 1
    err = capsys.readouterr().err
    assert "demo: rom: the rom stage is not implemented yet" in err
    assert "Traceback" not in err
    assert not (case.out / "rom.txt").exists()
    assert fake_stages.states(case)["modes"] == "up to date"


def test_busy_case_is_refused(case):
    with driver._case_lock(case), pytest.raises(driver.CaseBusy):
        driver.run_case(case, progress=False)


def test_clean_removes_out(case):
    driver.run_case(case, progress=False)
    driver.clean(case)
    assert not case.out.exists()
    assert set(fake_stages.states(case).values()) == {"missing"}
