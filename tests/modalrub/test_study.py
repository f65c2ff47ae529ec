"""Studies (modalrub/stages/study.py): grid keys checked like case.toml values, the
content-addressed cache of runs, the map rows and CSV, the adaptive bisection, ``--set``.

The cheap case: the pair basis (4 modes) at 2 revolutions per speed, a fraction of a second
per run, so that whole studies run in seconds; its verdicts are not the point here (the pair
basis is damped at every speed of the paper case, docs/contact.md). Where motions must change
along the speeds, the default basis at 4 revolutions (0.2 s a run): sustained from about 325
to 350 rad/s, damped around (measured with this case; the boundaries are not asserted).
"""

import csv
import dataclasses
import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from contact import read_simulation
from contact.engine import LocalEngine
from modalrub.cli import main, parse_set
from modalrub.errors import CaseError
from modalrub.grids import with_grid
from modalrub.loading import load_case, parse_case
from modalrub.stages import study
from tests.casefiles import CHEAP

RUBBING = CHEAP.replace('basis = "pair"', 'basis = "craig-bampton"').replace(
    "revolutions = 2.0", "revolutions = 4.0")


def _case(tmp_path, grid='"contact.friction" = [0.1, 0.5]\n', extra="", name="c",
          text=CHEAP):
    d = tmp_path / name
    d.mkdir(exist_ok=True)
    (d / "case.toml").write_text(text + extra + ("\n[study.grid]\n" + grid if grid else ""))
    return load_case(d)


def _run(case):
    with LocalEngine(1) as engine:
        return study.run_study(case, engine=engine)


# ------------------------------------------------------------------ the grid's keys


@pytest.mark.parametrize("grid, expected", [
    ('"disk.curvatrue" = [0.5]',
     'study.grid."disk.curvatrue": unknown key, expected a dotted name section.key (did you '
     "mean 'disk.curvature'?)"),
    ('"disk.curvature" = []',
     'study.grid."disk.curvature": expected a non-empty list of values, got []'),
    ('"contact.friction" = [0.1, "high"]',
     "study.grid.\"contact.friction\": expected a number in [0.0, 5.0], got 'high'"),
    ('"contact.friction" = [0.1, 9.0]',  # the schema's range of contact.friction
     'study.grid."contact.friction": expected a number in [0.0, 5.0], got 9.0'),
    ('"contact.friction" = [0.1, 0.1]',
     'study.grid."contact.friction": the value 0.1 is given twice'),
    ('"study.speed_count" = [3, 5]',
     'study.grid."study.speed_count": cannot be varied in a study: it sets the speed axis of '
     "the map (vary the speeds with study.adaptive)"),
    ('"outputs.histories" = [1]',
     'study.grid."outputs.histories": cannot be varied in a study: the outputs change no '
     "result"),
    # the same runs twice, stored twice under one address (they key no run)
    ('"limits.casing_yield_strength" = [3e8, 4e8]',
     'study.grid."limits.casing_yield_strength": cannot be varied in a study: the limits '
     "judge results and change none"),
    # a combination is checked as a case file: the clearance must stay below the blade roots
    # (checks._check_geometry: casing.radius - root radius = 0.4895 - 0.2795 = 0.21 m)
    ('"contact.clearance" = [0.01, 0.3]',
     "study.grid: at contact.clearance = 0.3: contact.clearance: expected less than "
     "casing.radius - (disk.tip_radius - disk.blade_length) = 0.21 m"),
])
def test_grid_keys_are_checked_like_case_values(tmp_path, grid, expected):
    with pytest.raises(CaseError) as err:
        parse_case(CHEAP + "\n[study.grid]\n" + grid + "\n", tmp_path / "case.toml")
    assert str(err.value).startswith(f"{tmp_path / 'case.toml'}: {expected}")


def test_dotted_grid_keys_quoted_or_not(tmp_path):
    quoted = parse_case(CHEAP + '[study.grid]\n"contact.friction" = [0.1, 0.5]\n',
                        tmp_path / "case.toml")
    dotted = parse_case(CHEAP + "[study.grid]\ncontact.friction = [0.1, 0.5]\n",
                        tmp_path / "case.toml")
    assert quoted.grid == dotted.grid == {"contact.friction": (0.1, 0.5)}


def test_set_values_are_checked_like_case_values(tmp_path):
    case = _case(tmp_path, grid="")
    with pytest.raises(CaseError, match=r"^--set: disk.curvatrue: unknown key.*did you mean "
                                        r"'disk.curvature'"):
        with_grid(case, parse_set(["disk.curvatrue=0.5"]))
    with pytest.raises(CaseError, match=r"^--set: contact.friction: expected a number in "
                                        r"\[0.0, 5.0\], got 'abc'$"):
        with_grid(case, parse_set(["contact.friction=0.1,abc"]))
    with pytest.raises(CaseError, match=r"^--set: contact.friction: expected a non-empty list"):
        with_grid(case, parse_set(["contact.friction="]))
    with pytest.raises(CaseError, match=r"^--set: friction: unknown key.*did you mean "
                                        r"'contact.friction'"):
        with_grid(case, parse_set(["friction=0.1"]))
    with pytest.raises(CaseError, match=r"^--set: contact: expected KEY"):
        parse_set(["contact"])


def test_set_parsing():
    # TOML values (integers, floats, booleans, quoted strings), bare words as strings
    assert parse_set(["contact.friction=0,0.5,1", "rom.basis=pair, craig-bampton",
                      "fem.sector=true,false", 'contact.method="lcp"']) == {
        "contact.friction": [0, 0.5, 1], "rom.basis": ["pair", "craig-bampton"],
        "fem.sector": [True, False], "contact.method": ["lcp"]}


def test_set_adds_to_and_replaces_the_case_grid(tmp_path):
    case = _case(tmp_path, grid='"contact.friction" = [0.1, 0.5]\n"disk.curvature" = [1.0]\n')
    new = with_grid(case, {"contact.friction": [0, 1], "disk.lean": [0.1]})
    assert new.grid == {"contact.friction": (0.0, 1.0), "disk.curvature": (1.0,),
                        "disk.lean": (0.1,)}
    # the grid is not part of the digest the sweep's stages compare, only of the study's
    assert new.section_digest("study") == case.section_digest("study")
    assert new.section_digest("study.grid") != case.section_digest("study.grid")


def test_bad_set_on_the_command_line_is_one_line_exit_2_nothing_written(tmp_path, capsys):
    case = _case(tmp_path, grid="")
    assert main(["run", str(case.directory), "--set", "disk.curvatrue=0.5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["modalrub: --set: disk.curvatrue: unknown key, expected a dotted name "
                   "section.key (did you mean 'disk.curvature'?)"]
    assert main(["run", str(case.directory), "--set", "contact.friction=0.1,x"]) == 2
    assert "expected a number in [0.0, 5.0], got 'x'" in capsys.readouterr().err
    assert sorted(p.name for p in case.directory.iterdir()) == ["case.toml"]


# ------------------------------------------------------------------ the cache


def test_rerun_extend_and_change_compute_only_what_is_missing(tmp_path):
    case = _case(tmp_path)
    first = _run(case)["study"]
    # 2 friction values x 3 speeds, one structure (friction does not change the modes)
    assert (first["runs"], first["computed"], first["cached"]) == (6, 6, 0)
    assert (first["structures"], first["structures_computed"]) == (1, 1)
    again = _run(case)["study"]
    assert (again["computed"], again["cached"], again["structures_computed"]) == (6 - 6, 6, 0)
    # one more value: its 3 speeds only
    wider = _run(with_grid(case, {"contact.friction": [0.1, 0.5, 0.9]}))["study"]
    assert (wider["runs"], wider["computed"], wider["cached"]) == (9, 3, 6)
    # a changed run key (time.revolutions, read by the simulate stage): every run again, on
    # the same structure
    text = case.path.read_text().replace("revolutions = 2.0", "revolutions = 2.5")
    case.path.write_text(text)
    longer = _run(load_case(case.path))["study"]
    assert (longer["computed"], longer["cached"], longer["structures_computed"]) == (6, 0, 0)
    # a structure key in the grid: a structure per value, runs for the new one only
    curved = _run(with_grid(load_case(case.path), {"disk.curvature": [1.0, 0.5]}))["study"]
    assert (curved["structures"], curved["structures_computed"]) == (2, 1)
    assert (curved["runs"], curved["computed"], curved["cached"]) == (12, 6, 6)


def test_a_point_is_finished_or_absent(tmp_path, monkeypatch):
    case = _case(tmp_path)
    _run(case)
    points = case.out / "points"
    runs = sorted(points.glob("run-*"))
    assert len(runs) == 6
    for p in runs:
        record = json.loads((p / "point.json").read_text())
        assert record["key"] == p.name.removeprefix("run-")
        assert read_simulation(p / "speed.npz").motion == record["row"]["motion"]
    # a write that dies after the run's file and before its record: nothing finished-looking
    victim = runs[0]
    shutil.rmtree(victim)
    original = Path.write_text

    def dying(self, *args, **kwargs):
        if self.name == "point.json" and self.parent.name.startswith(".partial-"):
            raise KeyboardInterrupt
        return original(self, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", dying)
    with pytest.raises(KeyboardInterrupt):
        _run(case)
    monkeypatch.undo()
    assert (victim.parent / f".partial-{victim.name}-{os.getpid()}" / "speed.npz").is_file()
    assert not victim.exists()
    assert [p.name for p in points.iterdir() if p.name.startswith(".partial-")]
    again = _run(case)["study"]
    assert (again["computed"], again["cached"]) == (1, 5)
    assert victim.is_dir() and not list(points.glob(".partial-*"))
    # a damaged record is not a finished point: recomputed, replaced
    (runs[1] / "point.json").write_text("{not json")
    (runs[2] / "speed.npz").unlink()
    again = _run(case)["study"]
    assert (again["computed"], again["cached"]) == (2, 4)
    assert json.loads((runs[1] / "point.json").read_text())["key"] == runs[1].name[4:]


def test_the_cache_checks_what_it_reuses(tmp_path):
    # each point records its files' and its row's digests: a truncated run file, an edited
    # motion, a record without digests and a damaged structure file are recomputed (each was
    # reused as it was found), and the recomputed points are the originals again
    case = _case(tmp_path)
    _run(case)
    points = case.out / "points"
    runs = sorted(points.glob("run-*"))
    before = {p.name: json.loads((p / "point.json").read_text())["row"] for p in runs}
    data = (runs[0] / "speed.npz").read_bytes()
    (runs[0] / "speed.npz").write_bytes(data[: len(data) // 2])
    record = json.loads((runs[1] / "point.json").read_text())
    record["row"]["motion"] = "divergent" if record["row"]["motion"] == "damped" else "damped"
    (runs[1] / "point.json").write_text(json.dumps(record))
    record = json.loads((runs[2] / "point.json").read_text())
    del record["files"]
    (runs[2] / "point.json").write_text(json.dumps(record))
    again = _run(case)["study"]
    assert (again["computed"], again["cached"]) == (3, 3)
    assert {p.name: json.loads((p / "point.json").read_text())["row"]["motion"]
            for p in runs} == {name: row["motion"] for name, row in before.items()}
    structure = next(points.glob("structure-*"))
    rom_file = structure / "rom.npz"
    rom_file.write_bytes(rom_file.read_bytes()[:100])
    again = _run(case)["study"]
    assert again["structures_computed"] == 1 and again["cached"] == 6


def test_a_worker_running_other_code_is_refused(tmp_path):
    # a result whose code digest is not this client's (a Dask worker started from another
    # checkout) is not stored under this code's content address: one line, nothing cached
    from contact.engine import EngineError

    class OtherCode(LocalEngine):
        def submit(self, fn, *args):
            def other(*a):
                out = fn(*a)
                return (*out[:-1], "0123456789abcdef")
            return super().submit(other, *args)

    case = _case(tmp_path)
    with OtherCode(1) as engine, pytest.raises(EngineError, match=r"local: a worker runs "
                                               r"other code than this client \(its digest "
                                               r"0123456789abcdef, this one's [0-9a-f]+\)"):
        study.run_study(case, engine=engine)
    assert not list((case.out / "points").glob("run-*"))
    assert not list((case.out / "points").glob("structure-*"))


@pytest.mark.slow
def test_killed_study_leaves_finished_points_and_resumes(tmp_path):
    # longer runs, so that the kill lands while they are in progress
    case = _case(tmp_path, grid='"contact.friction" = [0.1, 0.3, 0.5, 0.7]\n', text=RUBBING)
    script = ("import sys; from modalrub.loading import load_case; "
              "from modalrub.stages import study; from contact.engine import LocalEngine; "
              "study.run_study(load_case(sys.argv[1]), engine=LocalEngine(1))")
    proc = subprocess.Popen([sys.executable, "-c", script, str(case.path)],
                            start_new_session=True)
    points = case.out / "points"
    try:
        deadline = time.monotonic() + 60
        while len(list(points.glob("run-*"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
            assert proc.poll() is None, "the study ended before it was interrupted"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    done = sorted(points.glob("run-*"))
    assert 2 <= len(done) < 12
    for p in done:  # every point that looks finished is
        assert json.loads((p / "point.json").read_text())["row"]["motion"] == \
            read_simulation(p / "speed.npz").motion
    resumed = _run(load_case(case.path))["study"]
    assert (resumed["runs"], resumed["cached"], resumed["computed"]) == \
        (12, len(done), 12 - len(done))


# ------------------------------------------------------------------ the map


def test_map_rows_csv_and_show(tmp_path, capsys):
    case = _case(tmp_path)
    with LocalEngine(1) as engine:
        fragment = study.run_study(case, engine=engine)
    rows = fragment["map"]
    assert [(r["contact.friction"], r["omega"]) for r in rows] == [
        (mu, w) for mu in (0.1, 0.5) for w in (320.0, 340.0, 360.0)]
    for r in rows:
        record = json.loads((case.out / "points" / f"run-{r['point']}" / "point.json")
                            .read_text())
        assert r["motion"] == record["row"]["motion"]
        assert r["contact_fraction"] == record["row"]["contact_fraction"]
        assert r["omega"] == record["omega"]
        # the beam model's k = 4 critical speed, docs/calibration.md: 343.63 rad/s
        assert r["critical_speed_analytic"] == pytest.approx(343.63, abs=0.01)
    table = list(csv.DictReader(io.StringIO(study.map_csv("c", fragment))))
    assert [float(t["contact.friction"]) for t in table] == [r["contact.friction"]
                                                            for r in rows]
    assert [t["motion"] for t in table] == [r["motion"] for r in rows]
    assert [float(t["tail_amplitude_m"]) for t in table] == [r["tail_amplitude"] for r in rows]
    # the rubbing pattern of each point, as its run's row names it ("" where damped)
    assert [t["gap_pattern"] for t in table] == [
        json.loads((case.out / "points" / f"run-{r['point']}" / "point.json").read_text())
        ["row"]["gap_pattern"] for r in rows]
    assert all(bool(t["gap_pattern"]) == (t["motion"] != "damped") for t in table)
    # through the summary: show --map-csv prints the map, show a line per friction value
    summary = {"case": "c", "stages": {}, **fragment}
    (case.out / "summary.json").write_text(json.dumps(summary))
    assert main(["show", "--map-csv", str(case.directory)]) == 0
    assert capsys.readouterr().out == study.map_csv("c", fragment)
    assert main(["show", str(case.directory)]) == 0
    out = capsys.readouterr().out
    assert "map over contact.friction (2 combinations, full grid):" in out
    for mu in ("0.1", "0.5"):
        line = next(x for x in out.splitlines()
                    if x.strip().startswith(f"contact.friction = {mu}:"))
        motions = [r["motion"] for r in rows if f"{r['contact.friction']:g}" == mu]
        assert motions[0] in line and "rad/s (Omega_ct 343.6)" in line
    assert "map points: 6 runs against 6 of the equivalent full grid (100%)" in out


# ------------------------------------------------------------------ adaptive refinement


def _synthetic(w):
    # two boundaries placed off every dyadic point of the grids below
    return "sustained" if 317.3 < w < 352.9 else "damped"


def test_bisection_finds_boundaries_to_tolerance_with_fewer_evaluations():
    coarse = [300.0 + 10 * i for i in range(11)]
    calls = []

    def evaluate(batch):
        calls.extend(batch)
        return [_synthetic(w) for w in batch]

    known = study.bisect(coarse, 0.625, evaluate)
    assert len(calls) == len(set(calls)) == len(known)  # nothing evaluated twice
    s = sorted(known)
    changes = [(a, b) for a, b in zip(s, s[1:], strict=False) if known[a] != known[b]]
    assert len(changes) == 2
    for (a, b), edge in zip(changes, (317.3, 352.9), strict=True):
        assert a < edge < b and b - a <= 0.625
    # 10 rad/s to 0.625: 4 levels; the full grid of that resolution has 10 * 16 + 1 points
    assert study.equivalent_count(coarse, 0.625) == 161
    # the coarse 11, then one midpoint per level in each of the 2 intervals holding an edge
    assert len(known) == 11 + 2 * 4
    # every point lies on the equivalent full grid
    assert all(abs((w - 300.0) / 0.625 - round((w - 300.0) / 0.625)) < 1e-9 for w in known)


def test_bisection_does_not_depend_on_the_order_results_come_back():
    coarse = [300.0 + 12.5 * i for i in range(9)]
    batch = study.bisect(coarse, 0.5, lambda ws: [_synthetic(w) for w in ws])
    rng = random.Random(3)
    for _ in range(5):  # results arriving in random order, midpoints submitted at once
        known, pending = {}, set(coarse)
        while pending:
            w = rng.choice(sorted(pending))
            pending.discard(w)
            known[w] = _synthetic(w)
            pending.update(study.next_speeds(known, 0.5, pending))
        assert known == batch


@pytest.mark.slow
def test_adaptive_map_on_a_cheap_case(tmp_path):
    case = _case(tmp_path, grid='"contact.friction" = [0.1]\n', text=RUBBING,
                 extra="adaptive = true\nrefine_tolerance = 3.125\n")  # into its [study]
    assert case.study.adaptive and case.study.refine_tolerance == 3.125
    case = case.replace(study=dataclasses.replace(case.study, speed_start=300.0,
                                                  speed_stop=400.0, speed_count=5))
    fragment = _run(case)
    info = fragment["study"]
    # 25 rad/s to 3.125: 3 levels; 4 * 8 + 1 speeds
    assert info["equivalent_runs"] == 33
    assert info["runs"] < info["equivalent_runs"]
    # the full grid of the same resolution, run as a plain (non-adaptive) map
    full = case.replace(study=dataclasses.replace(case.study, adaptive=False, speed_count=33))
    full_rows = {(r["contact.friction"], r["omega"]): r["motion"] for r in _run(full)["map"]}
    for mu in (0.1,):
        known = {r["omega"]: r["motion"] for r in fragment["map"]
                 if r["contact.friction"] == mu}
        for w, m in known.items():  # the same runs (the cache shares them, and they agree)
            assert full_rows[(mu, w)] == m
        s = sorted(known)
        # every motion change bracketed to the tolerance
        for a, b in zip(s, s[1:], strict=False):
            if known[a] != known[b]:
                assert b - a <= 3.125
        # a coarse interval whose ends differ and inside which the full grid changes once:
        # the adaptive map finds that change between the same two neighbours
        grid = sorted(w for (f, w) in full_rows if f == mu)
        found = 0
        coarse = case.speed_values()
        for lo, hi in zip(coarse, coarse[1:], strict=False):
            inside = [w for w in grid if lo <= w <= hi]
            changes = [(a, b) for a, b in zip(inside, inside[1:], strict=False)
                       if full_rows[(mu, a)] != full_rows[(mu, b)]]
            if len(changes) == 1 and known[lo] != known[hi]:
                a, b = changes[0]
                assert a in known and b in known
                found += 1
        assert found >= 1


@pytest.mark.slow
def test_the_report_draws_the_map(tmp_path):
    case = _case(tmp_path, extra="\n[outputs]\nmode_shapes = false\nanimations = false\n"
                                  "histories = 0\n")
    from modalrub.stages import modes, report, rom, simulate

    modes.run(case)
    rom.run(case)
    simulate.run(case)
    with LocalEngine(1) as engine:
        fragment = study.run_study(case, engine=engine)
    for path, text in zip(study.outputs(case), (json.dumps(fragment, indent=1),
                                                study.map_csv(case.name, fragment)),
                          strict=True):
        path.write_text(text)
    assert study.outputs(case)[0] in report.STAGE.inputs(case)  # a new map redraws it
    report.run(case)
    page = report.outputs(case)[0].read_text()
    assert 'id="fig-map"' in page and "Map over contact.friction" in page
    assert "6 runs, against 6 for the full grid" in page


@pytest.mark.slow
def test_a_new_grid_reruns_the_study_not_the_sweep(tmp_path, capsys):
    case = _case(tmp_path, grid="")
    d = str(case.directory)
    assert main(["run", d, "--until", "study", "--set", "contact.friction=0.1"]) == 0
    assert main(["run", d, "--until", "study", "--set", "contact.friction=0.1,0.5"]) == 0
    out = capsys.readouterr()
    second = out.out.split("c:\n")[2]
    assert "  ok   simulate (up to date)" in second and "  run  study" in second
    assert "study: contact.friction = 0.1 0.5; 6 runs (3 computed now, 3 cached)" in out.err
    summary = json.loads((case.out / "summary.json").read_text())
    assert len(summary["map"]) == 6 and summary["study"]["cached"] == 3
    # without a grid there is no study stage to stop at
    assert main(["run", d, "--until", "study"]) == 2
    assert "the study stage is not part of a case without a study grid" in \
        capsys.readouterr().err


def test_bisection_of_non_dyadic_widths_stays_on_the_equivalent_grid():
    # a coarse grid in fractions of Omega_ct (0.85 to 1.15 by 0.05) whose widths are a few
    # ulps off 4 x 0.0125: levels() gives 2 bisections, and no interval is cut a third time
    import numpy as np

    coarse = list(np.linspace(0.85, 1.15, 7))
    tol = 0.0125
    assert all(study.levels(b - a, tol) == 2 for a, b in zip(coarse, coarse[1:], strict=False))
    for edge in np.linspace(0.851, 1.149, 41):  # one boundary anywhere in the range
        known = study.bisect(coarse, tol,
                             lambda ws, e=edge: ["S" if w > e else "d" for w in ws])
        assert len(known) == 7 + 2  # the coarse grid and two levels in one interval
        step = (coarse[1] - coarse[0]) / 4
        assert all(abs((w - 0.85) / step - round((w - 0.85) / step)) < 1e-6 for w in known)


def test_grid_keys_given_twice_and_an_adaptive_map_that_cannot_refine_are_refused(tmp_path):
    from modalrub.errors import CaseError
    from modalrub.loading import parse_case

    with pytest.raises(CaseError, match='study.grid."contact.friction": given twice'):
        parse_case('[study.grid]\n"contact.friction" = [0.1]\ncontact.friction = [0.2]\n',
                   tmp_path / "case.toml")
    text = ('[study]\nspeed_start = 300.0\nspeed_stop = 400.0\nspeed_count = 11\n'
            'adaptive = true\nrefine_tolerance = {}\n[study.grid]\n"contact.friction" = [0.1]\n')
    with pytest.raises(CaseError, match="study.refine_tolerance: expected less than the "
                       "widest interval of the coarse speeds \\(10 rad/s"):
        parse_case(text.format(10.0), tmp_path / "case.toml")
    assert parse_case(text.format(2.5), tmp_path / "case.toml").study.refine_tolerance == 2.5


def test_the_map_warns_where_the_atlas_marks_its_combinations_failing(tmp_path):
    # contact.guard's regions (docs/atlas.md): the pair with the projected lagrange correction
    # above mu = 0.5 and the pair at low friction; the default basis at mu = 0.1 none
    from types import SimpleNamespace

    from modalrub.grids import override
    from modalrub.loading import parse_case

    base = parse_case('[rom]\nbasis = "pair"\n', tmp_path / "case.toml")
    combos = [SimpleNamespace(values={"contact.friction": mu},
                              case=override(base, {"contact.friction": mu}))
              for mu in (0.1, 1.0)]
    lines = study.study_warnings(combos, [{"omega": 300.0, "solver_failures": 0}])
    assert len(lines) == 2
    assert lines[0].startswith("warning: pair basis at low friction") and \
        lines[0].endswith("(at contact.friction = 0.1)")
    assert lines[1].startswith("warning: pair basis with lagrange at high friction") and \
        lines[1].endswith("(at contact.friction = 1)")
    failed = study.study_warnings(combos[:1], [{"omega": 310.0, "solver_failures": 3}])
    assert "the lagrange contact solver failed in 3 steps at 1 speed(s) (310 rad/s)" in \
        failed[-1]
    sound = parse_case("", tmp_path / "case.toml")
    assert study.study_warnings([SimpleNamespace(values={"contact.friction": 0.1},
                                                 case=sound)], []) == []


def test_bisection_stops_at_adjacent_floats():
    # a tolerance below the floats' resolution (the case check refuses it, this is the loop's
    # own guard): two adjacent floats have no midpoint between them, so nothing is submitted
    import math

    a = 300.0
    b = math.nextafter(a, 400.0)
    assert study.next_speeds({a: "damped", b: "sustained"}, 0.0) == []
    assert study.next_speeds({a: "damped", 301.0: "sustained"}, 0.0) == [300.5]


def test_a_failing_run_is_named_by_its_combination(tmp_path, monkeypatch, capsys):
    # a run that raises inside a map: one line naming the combination and the speed, then
    # the run's error (it was the bare error, and the workers' dumps of it)
    from contact import sweep

    real = sweep.speed_task

    def failing(face, settings, speed, extra=None):
        if settings.friction == 0.5 and speed == 340.0:
            raise ZeroDivisionError("division by zero")
        return real(face, settings, speed, extra)

    monkeypatch.setattr(sweep, "speed_task", failing)
    case = _case(tmp_path)
    with pytest.raises(study.RunFailed, match=r"^the run at contact.friction = 0.5, 340 rad/s "
                                              r"failed: ZeroDivisionError: division by zero$"):
        _run(case)
    monkeypatch.undo()
    again = _run(load_case(case.path))["study"]  # what finished is cached, the rest computed
    assert again["runs"] == 6 and again["computed"] >= 1 and \
        again["computed"] + again["cached"] == 6


def test_a_structure_the_case_refuses_is_named_by_its_grid_values(tmp_path):
    # a combination whose disk has a mechanism (modes refuses its k-pair): one line naming
    # the case file, the grid key and the combination (it named the worker's temporary copy
    # of the case)
    case = _case(tmp_path, grid='"beam.root_tangential_stiffness" = [1e-30, 1.67e5]\n'
                 '"beam.root_rotational_stiffness" = [1e-30]\n'
                 '"contact.friction" = [0.1]\n')
    with pytest.raises(CaseError) as err:
        _run(case)
    assert str(err.value).startswith(
        f"{case.path}: study.grid: at beam.root_tangential_stiffness = 1e-30, "
        "beam.root_rotational_stiffness = 1e-30: disk: the k = 4 pair's frequency is ")


def test_a_map_in_critical_units_is_bounded_as_a_whole_before_any_run(tmp_path):
    # its speeds are fractions of each combination's Omega_ct, known once its structure is:
    # the whole map is estimated then, before any run is sent (it ran unbounded)
    frictions = ", ".join(f"{i / 100:g}" for i in range(100))
    case = _case(tmp_path, grid=f'"disk.curvature" = [0.5, 1.0]\n"contact.friction" = '
                 f'[{frictions}]\n',
                 text=CHEAP.replace("revolutions = 2.0", "revolutions = 200.0").replace(
                     "[study]\n", '[study]\nspeed_unit = "critical"\n').replace(
                     "speed_start = 320.0\nspeed_stop = 360.0", "speed_start = 0.9\n"
                     "speed_stop = 1.1"))
    with pytest.raises(CaseError, match=r"study.grid: the map would write .* GiB of results "
                                        r"\(200 combinations of 3 speeds"):
        _run(case)
    points = case.out / "points"
    assert len(list(points.glob("structure-*"))) == 2 and not list(points.glob("run-*"))


def test_ctrl_c_in_a_map_counts_every_run_known(tmp_path, monkeypatch):
    # interrupted while the third run is being stored: 2 runs done of the 6 known (the one in
    # hand is still to do); the line counted the one in hand nowhere ("2 of 5 runs under way")
    from contact.engine import Interrupted

    real, calls = study._store, []

    def store(final, files, record):
        if final.name.startswith("run-"):
            calls.append(final)
            if len(calls) == 3:
                raise KeyboardInterrupt
        return real(final, files, record)

    monkeypatch.setattr(study, "_store", store)
    with pytest.raises(Interrupted, match=r"^interrupted after 2 of 6 runs$"):
        _run(_case(tmp_path))
    monkeypatch.undo()
    again = _run(load_case(tmp_path / "c" / "case.toml"))["study"]
    assert (again["computed"], again["cached"]) == (4, 2)
