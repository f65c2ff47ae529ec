"""The atlas's guard rails (contact.guard) and the record of a failed contact solve."""

import dataclasses
import json

import numpy as np
import pytest

from contact import guard, read_sweep
from contact.sweep import run_sweep
from modalrub.cli import main
from rom import reduced_interface
from tests.casefiles import run_settings
from tests.rom.synthetic import casing_modes, disk_modes


def _names(setup):
    return [line.split(" (docs/atlas.md)")[0].removeprefix("warning: ")
            for line in guard.warnings(setup)]


def test_failing_combinations_warn_and_sound_ones_do_not():
    # the atlas (docs/atlas.md, docs/data/atlas.jsonl): the pair with the projected lagrange
    # correction diverges at mu = 1 where the full order is damped; the default basis with
    # exact multipliers at the case's mu = 0.1 agrees with the full order at every step
    bad = guard.Setup(method="lagrange", basis="pair", friction=1.0)
    assert _names(bad) == ["pair basis with lagrange at high friction"]
    assert all(line.startswith("warning: ") for line in guard.warnings(bad))
    assert "use contact.method = \"lcp\" with the pair" in guard.warnings(bad)[0]
    for mu in (0.0, 0.1, 0.5, 1.0):  # sound wherever the atlas found it sound
        for method in ("lagrange", "lcp"):
            assert guard.warnings(guard.Setup(method, "craig-bampton", mu)) == []
    assert guard.warnings(guard.Setup("penalty", "craig-bampton", 0.1, 1e9)) == []
    assert guard.warnings(guard.Setup("lagrange", "full", 2.0)) == []
    assert guard.warnings(guard.Setup("lcp", "pair", 0.5)) == []
    # each region by its own setup
    assert _names(guard.Setup("lcp", "pair", 0.1)) == ["pair basis at low friction"]
    assert _names(guard.Setup("penalty", "pair", 0.5, 1e10)) == \
        ["pair basis with the penalty law and friction"]
    assert _names(guard.Setup("penalty", "craig-bampton", 0.1, 1e8)) == ["soft penalty law"]
    assert _names(guard.Setup("lagrange", "craig-bampton", 2.0)) == \
        ["reduced basis at very high friction"]


def test_show_warns_from_the_case_keys_before_any_run(tmp_path, capsys):
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "case.toml").write_text('[rom]\nbasis = "pair"\n[contact]\nmethod = "lagrange"\n'
                                   "friction = 1.0\n")
    sound = tmp_path / "sound"
    sound.mkdir()
    (sound / "case.toml").write_text("")  # the defaults: craig-bampton, lagrange, mu = 0.1
    assert main(["show", str(bad)]) == 0
    out = capsys.readouterr().out
    assert "  warning: pair basis with lagrange at high friction (docs/atlas.md)" in out
    assert main(["show", str(sound)]) == 0
    assert "warning" not in capsys.readouterr().out


@pytest.fixture(scope="module")
def face():
    return reduced_interface(disk_modes(), casing_modes())


@pytest.fixture(scope="module")
def paper_face():
    """The paper's beam model in the default basis (201 modes)."""
    from modalrub.loading import parse_case
    from modalrub.stages._modes_beam import compute
    from rom import build_interface

    return build_interface(*compute(parse_case("", "case.toml")), basis="craig-bampton")


def test_an_iteration_cap_that_is_hit_is_a_recorded_failure(tmp_path, paper_face, capsys):
    # one Gauss-Seidel sweep does not solve a step where several blades touch the paper
    # case rubbing near Omega_ct; 200 (the default) do on these runs
    face = paper_face
    speeds = [330.0, 340.0]
    base = run_settings(clearance=0.01, friction=0.1, method="lcp", revolutions=2.0,
                       output_rate=5000.0)
    capped = run_sweep(face, dataclasses.replace(base, lcp_iterations=1), speeds,
                       directory=tmp_path / "capped")
    sound = run_sweep(face, base, speeds, directory=tmp_path / "sound")
    assert np.all(sound.solver_failures == 0)
    assert all("contact solver failed" not in r for r in sound.reason)
    assert np.all(capped.solver_failures > 0)
    assert capped.confidence == ("low", "low")
    assert all("the lcp contact solver failed in" in r for r in capped.reason)
    # the record: in the sweep file, in each run's stats, in the summary rows
    back = read_sweep(tmp_path / "capped")
    np.testing.assert_array_equal(back.solver_failures, capped.solver_failures)
    run = back.simulation(0)
    assert run.stats["solver_failures"] == capped.solver_failures[0]
    assert 0 < run.stats["first_solver_failure"] < run.time[-1]
    assert [r.solver_failures for r in capped.rows()] == capped.solver_failures.tolist()
    assert sound.rows()[0].solver_failures == 0
    # show: one warning line naming the speeds and the remedy, none for the sound sweep
    lines = guard.sweep_warnings(capped.omega, capped.solver_failures, capped.info)
    failure = [line for line in lines if "contact solver failed" in line]
    assert len(failure) == 1 and "(330, 340 rad/s)" in failure[0]
    assert "contact.lcp_iterations" in failure[0]
    assert not [line for line in guard.sweep_warnings(sound.omega, sound.solver_failures,
                                                      sound.info) if "failed" in line]
    case = tmp_path / "c"
    (case / "out").mkdir(parents=True)
    (case / "case.toml").write_text("")
    (case / "out" / "summary.json").write_text(json.dumps(
        {"case": "c", "stages": {}, "sweep": [r.summary() for r in capped.rows()],
         "warnings": lines}))
    assert main(["show", str(case)]) == 0
    assert f"  {failure[0]}" in capsys.readouterr().out.splitlines()


def test_a_sweep_file_without_the_record_reads_as_no_failures(tmp_path, face):
    import zipfile

    s = run_settings(clearance=0.01, friction=0.1, method="lcp", revolutions=2.0,
                    output_rate=5000.0)
    run_sweep(face, s, [340.0], directory=tmp_path)
    path = tmp_path / "sweep.npz"
    old = tmp_path / "old.npz"
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(old, "w") as dst:
        for item in src.infolist():
            if item.filename != "solver_failures.npy":
                dst.writestr(item, src.read(item.filename))
    old.replace(path)
    assert read_sweep(tmp_path).solver_failures.tolist() == [0]


def test_the_regions_cover_every_failing_run_of_the_atlas():
    # the stored atlas (bench/atlas.py --out docs/data/atlas.jsonl): every run inside the
    # stability limit that blew up or gave another verdict than the converged full order
    # stands in a region, and every region holds at least one such run (its evidence)
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "docs" / "data" / "atlas.jsonl"
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    basis = {"pair": "pair", "default": "craig-bampton", "full": "full"}
    evidence = {r.name: 0 for r in guard.REGIONS}
    points = [r for r in rows if r["kind"] == "point" and r["h_ratio_value"] < 1.0]
    assert len(points) > 400
    for r in points:
        setup = guard.Setup(r["method"], basis[r["basis"]], r["mu"],
                            r["penalty_stiffness"] or 1e8)
        regions = [g.name for g in guard.REGIONS if g.applies(setup)]
        if r["outcome"] != "stable_accurate":
            assert regions, f"a failing run outside every region: {r}"
            for name in regions:
                evidence[name] += 1
    assert all(evidence.values()), evidence
