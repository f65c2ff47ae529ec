"""What a run prints: each stage's start and end with its wall time; with several cases,
every line behind its case's name (also when the cases run side by side)."""

import io
import re
import subprocess
import sys
from pathlib import Path

from modalrub import console, driver
from modalrub.loading import load_case
from tests.casefiles import toml_text

from . import fake_stages

ROOT = Path(__file__).resolve().parents[2]
DONE = re.compile(r"^  done (\w+) \(\d+\.\d s\)$")


def test_a_single_case_prints_each_stage_and_its_time(case, capsys):
    assert driver.run_cases([case]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "demo:"
    for name in fake_stages.NAMES:
        i = lines.index(f"  run  {name}")
        assert DONE.match(lines[i + 1]).group(1) == name
    assert driver.run_cases([case]) == 0  # up to date: no time, nothing ran
    assert capsys.readouterr().out.splitlines()[1:] == [
        f"  ok   {n} (up to date)" for n in fake_stages.NAMES]


def _two_cases(tmp_path, names=("alpha", "beta-two")):
    cases = []
    for name in names:
        d = tmp_path / name
        d.mkdir()
        (d / "case.toml").write_text("[contact]\nfriction = 0.1\n")
        cases.append(load_case(d))
    return cases


def _printing_stages(fail: str | None = None):
    """The fake stages, each printing two lines and one on stderr (``fail`` then refusing to
    run: an expected failure, reported as its message alone)."""
    from modalrub.stages import StageNotImplemented

    stages = []
    for st in fake_stages.STAGES:
        def run(case, *, jobs=1, progress=False, _run=st.run, _name=st.name):
            print(f"{_name} says hello")
            sys.stdout.write("in two ")
            sys.stdout.write("pieces\n")
            print(f"{_name} warns", file=sys.stderr)
            if _name == fail:
                raise StageNotImplemented(f"{_name} refuses")
            return _run(case, jobs=jobs, progress=progress)
        stages.append(st.__class__(**{**st.__dict__, "run": run}))
    return stages


def test_several_cases_in_turn_prefix_every_line(tmp_path, monkeypatch, capsys):
    cases = _two_cases(tmp_path)
    monkeypatch.setattr(driver, "stages_for",
                        lambda c: _printing_stages(fail="simulate" if c.name == "beta-two"
                                                   else None))
    assert driver.run_cases(cases, jobs=1) == 1
    captured = capsys.readouterr()
    out, err = captured.out.splitlines(), captured.err.splitlines()
    for line in out + err:
        assert line.startswith(("alpha:    ", "beta-two: ")), line
    alpha = [line[len("alpha:    "):] for line in out if line.startswith("alpha:")]
    assert alpha[:3] == ["  run  modes", "modes says hello", "in two pieces"]
    assert DONE.match(alpha[3]).group(1) == "modes"
    assert "beta-two: modalrub: simulate: simulate refuses" in err  # the name once
    assert "beta-two: rom warns" in err and "alpha:    report warns" in err
    assert not any(line.endswith(":") for line in out)  # no header line per case
    assert any(re.match(r"^beta-two:   fail simulate \(\d+\.\d s\)$", line) for line in out)


def test_prefixed_stream_writes_whole_lines():
    sink = io.StringIO()
    s = console.Prefixed(sink, "c: ")
    s.write("ab")
    assert sink.getvalue() == ""  # a partial line waits
    s.write("c\nde\n\nf")
    assert sink.getvalue() == "c: abc\nc: de\nc: \n"
    s.write("\rg")
    s.flush()
    assert sink.getvalue().endswith("c: f\rc: g")
    s.finish()
    assert sink.getvalue().endswith("c: g\n")


def test_two_cases_side_by_side_carry_their_names(tmp_path):
    """Two tiny cases of the real pipeline, run together by the command line."""
    dirs = []
    for name in ("tiny-a", "tiny-bb"):
        d = tmp_path / name
        d.mkdir()
        (d / "case.toml").write_text(toml_text({
            "rom": {"basis": "pair"}, "study": {"speeds": [320.0, 330.0]},
            "time": {"revolutions": 1.0}}))
        dirs.append(str(d))
    cmd = [sys.executable, "-m", "modalrub.cli", "run", *dirs, "--until", "simulate",
           "--jobs", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    by_case = {"tiny-a": [], "tiny-bb": []}
    for line in lines:
        m = re.match(r"^(tiny-a|tiny-bb):\s+(.*)$", line)
        assert m, f"a line without its case's name: {line!r}"
        by_case[m.group(1)].append(m.group(2))
    for name, got in by_case.items():
        assert [g for g in got if g.startswith("run")] == \
            ["run  modes", "run  rom", "run  simulate"], (name, got)
        assert [DONE.match("  " + g).group(1) for g in got if g.startswith("done")] == \
            ["modes", "rom", "simulate"]
    # no progress bars in a log: stderr holds only the cases' warnings (contact.guard: the
    # pair basis misses the rub), each with its case's name
    assert all(re.match(r"^(tiny-a|tiny-bb):\s+warning: ", line)
               for line in proc.stderr.splitlines()), proc.stderr


def test_prefixed_stream_outliving_its_target_does_not_raise():
    # io's finaliser flushes the wrapper after the captured stream it wraps was closed
    # (seen under pytest on Python 3.13 as an unraisable ValueError)
    from modalrub.console import Prefixed

    target = io.StringIO()
    wrapper = Prefixed(target, "case: ")
    wrapper.write("a whole line\npartial")
    assert target.getvalue() == "case: a whole line\n"
    target.close()
    wrapper.flush()
    wrapper.close()
