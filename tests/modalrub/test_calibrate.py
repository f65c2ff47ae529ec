"""modalrub calibrate (the disk springs fitted to target critical speeds) and show's warning
for springs fitted for another geometry (docs/calibration.md)."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from modalrub import calibration
from modalrub.cli import main
from modalrub.loading import parse_case
from modalrub.schema import Beam, Calibration
from modalrub.stages import _modes_beam

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "cases" / "paper-n22-k4" / "case.toml"
SPRINGS = ("root_tangential_stiffness", "root_rotational_stiffness", "coupling_stiffness")


def _critical_speeds(path: Path, ks) -> np.ndarray:
    """Omega_ct(k) = (omega_c + omega_bd) / k of a case file, by the modes stage's beam model
    (not by the fit's code)."""
    case = parse_case(path.read_text(), path)
    disk, casing = _modes_beam.compute(case)
    table_d = dict(zip(disk.ks.tolist(), disk.frequencies, strict=True))
    table_c = dict(zip(casing.ks.tolist(), casing.frequencies, strict=True))
    return np.array([(table_c[k] + table_d[k]) / k for k in ks])


def _case(tmp_path, text: str, name: str = "c") -> Path:
    d = tmp_path / name
    d.mkdir()
    (d / "case.toml").write_text(text)
    return d


def test_calibrate_reaches_the_targets_of_a_short_case(tmp_path, capsys):
    # a 14-blade disk: the paper's springs miss the paper's targets by far
    text = "# a short case\n[disk]\nn_blades = 14   # fewer blades\n"
    d = _case(tmp_path, text)
    targets = np.array(Calibration().targets)
    ks = [int(k) for k in Calibration().nodal_diameters]
    before = _critical_speeds(d / "case.toml", ks)
    assert np.max(np.abs(before / targets - 1)) > 10 * calibration.TOLERANCE
    assert main(["calibrate", str(d)]) == 0
    out = capsys.readouterr().out
    written = d / "case.calibrated.toml"
    assert (d / "case.toml").read_text() == text  # the case's own file untouched
    assert f"written: {written}" in out  # tmp_path lies outside the working folder
    after = _critical_speeds(written, ks)
    assert np.max(np.abs(after / targets - 1)) <= calibration.TOLERANCE
    for k, w in zip(ks, after, strict=True):  # the achieved speeds it prints are these
        assert f"{w:.2f}" in out.split(f"\n  {k:4d} ", 1)[1].split("\n")[0]
    # the file keeps the case's comments and records the fit
    new = written.read_text()
    assert "# a short case" in new and "# fewer blades" in new
    assert "achieved Omega_ct, k = 4" in new and "residual" in new
    fitted = parse_case(new, written)
    assert fitted.calibration.n_blades == 14
    assert fitted.calibration.targets == tuple(targets)
    assert not list(d.glob(".*.tmp"))  # no temporary file left


def test_targets_option_and_out_path(tmp_path, capsys):
    d = _case(tmp_path, "[disk]\nn_blades = 22\n")
    out = tmp_path / "elsewhere.toml"
    assert main(["calibrate", str(d), "--targets", "3=295,4=340", "--out", str(out)]) == 0
    assert not (d / "case.calibrated.toml").exists()
    speeds = _critical_speeds(out, [3, 4])
    assert np.allclose(speeds, [295.0, 340.0], rtol=calibration.TOLERANCE)
    assert parse_case(out.read_text(), out).calibration.nodal_diameters == (3.0, 4.0)
    # the case's own file only when --out names it
    assert main(["calibrate", str(d), "--targets", "3=295,4=340", "--out",
                 str(d / "case.toml")]) == 0
    assert "[calibration]" in (d / "case.toml").read_text()


def test_n24_refit_differs_from_the_n22_springs(tmp_path, capsys):
    paper = Beam()
    n22, n24 = tmp_path / "n22.toml", tmp_path / "n24.toml"
    assert main(["calibrate", str(PAPER.parent), "--out", str(n22)]) == 0
    assert main(["calibrate", str(ROOT / "cases" / "paper-n24-k3"), "--out", str(n24)]) == 0
    b22 = parse_case(n22.read_text(), n22).beam
    b24 = parse_case(n24.read_text(), n24).beam
    # N = 22 gives back the springs of docs/calibration.md; N = 24 others
    assert [getattr(b22, s) for s in SPRINGS] == [getattr(paper, s) for s in SPRINGS]
    assert [getattr(b24, s) for s in SPRINGS] != [getattr(paper, s) for s in SPRINGS]
    ks = [3, 4, 5]
    targets = np.array(Calibration().targets)
    assert np.max(np.abs(_critical_speeds(n24, ks) / targets - 1)) <= calibration.TOLERANCE
    # the N = 22 springs on N = 24 are further off than the fit allows
    off = _critical_speeds(ROOT / "cases" / "paper-n24-k3" / "case.toml", ks)
    assert np.max(np.abs(off / targets - 1)) > calibration.TOLERANCE


@pytest.mark.parametrize("text, args, expected", [
    ('[model]\ntype = "fem"\n', [], "case.toml: model.type: calibrate fits the 1D beam "
     "model's disk springs"),
    ("", ["--targets", "11=300"], "--targets: k = 11: expected a nodal diameter in [2, 10]"),
    ("", ["--targets", "1=300"], "--targets: k = 1: expected a nodal diameter in [2, 10]"),
    ("", ["--targets", "3=0"], "--targets: k = 3: expected a critical speed in rad/s > 0"),
    ("", ["--targets", "3=-5"], "--targets: k = 3: expected a critical speed in rad/s > 0"),
    ("", ["--targets", "3=100"], "--targets: k = 3: Omega_ct = 100 rad/s needs a disk "
     "frequency"),
    ("", ["--targets", "three=300"], "--targets: expected k=OMEGA,..."),
    ("[model]\nnodal_diameter = 3\n[disk]\nn_blades = 8\n", [],
     "case.toml: calibration.nodal_diameters: k = 4: expected a nodal diameter in [2, 3]"),
    ("[calibration]\ntargets = [300.0]\n", [], "case.toml: calibration.targets: expected 3 "
     "critical speeds"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, text, args, expected):
    d = _case(tmp_path, text)
    assert main(["calibrate", str(d), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("modalrub: ")
    assert expected in err[0]
    assert sorted(p.name for p in d.iterdir()) == ["case.toml"]


def test_out_into_a_missing_folder_is_refused(tmp_path, capsys):
    d = _case(tmp_path, "")
    assert main(["calibrate", str(d), "--out", str(tmp_path / "no" / "x.toml")]) == 2
    assert capsys.readouterr().err.strip().startswith("modalrub: --out: ")


def test_a_long_fit_says_how_far_it_is(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(calibration, "PROGRESS_AFTER", 0.0)
    d = _case(tmp_path, "")
    assert main(["calibrate", str(d)]) == 0
    assert "evaluations, Omega_ct within" in capsys.readouterr().err


def _warnings(text: str) -> list[str]:
    return [line for line in text.splitlines() if "modalrub calibrate" in line]


def test_show_warns_when_n_differs_from_the_fit(tmp_path, capsys):
    paper = tmp_path / "paper"
    paper.mkdir()
    shutil.copy(PAPER, paper / "case.toml")
    changed = _case(tmp_path, PAPER.read_text().replace("n_blades = 22", "n_blades = 24"),
                    "n24")
    assert main(["show", str(paper)]) == 0
    assert _warnings(capsys.readouterr().out) == []
    assert main(["show", str(changed)]) == 0
    lines = _warnings(capsys.readouterr().out)
    assert len(lines) == 1
    assert "fitted for N = 22" in lines[0] and "not for N = 24" in lines[0]
    # with results, and as data (the warning on stderr, stdout the data)
    (changed / "out").mkdir()
    (changed / "out" / "summary.json").write_text("{}")
    assert main(["show", str(changed)]) == 0
    assert len(_warnings(capsys.readouterr().out)) == 1
    assert main(["show", "--json", str(changed)]) == 0
    res = capsys.readouterr()
    assert _warnings(res.out) == [] and len(_warnings(res.err)) == 1
    # refitted for N = 24: no warning
    assert main(["calibrate", str(changed), "--out", str(changed / "case.toml")]) == 0
    capsys.readouterr()
    assert main(["show", str(changed)]) == 0
    assert _warnings(capsys.readouterr().out) == []


@pytest.mark.parametrize("edit, said", [
    ("blade_length = 0.2 ", "blade length 0.25 m"),
    ("lean = 0.2 ", "lean 0.3"),
])
def test_show_warns_when_the_blade_differs_from_the_fit(tmp_path, capsys, edit, said):
    key, _, value = edit.partition(" = ")
    new = {"blade_length": "0.25 ", "lean": "0.3 "}[key]
    d = _case(tmp_path, PAPER.read_text().replace(edit, f"{key} = {new}"))
    assert main(["show", str(d)]) == 0
    lines = _warnings(capsys.readouterr().out)
    assert len(lines) == 1 and f"not for {said}" in lines[0]


def test_show_does_not_warn_for_the_curvature_or_the_2d_model(tmp_path, capsys):
    # the paper's studies vary the curvature with the same springs
    d = _case(tmp_path, "[disk]\ncurvature = 0.7\n")
    f = _case(tmp_path, '[model]\ntype = "fem"\n[disk]\nn_blades = 24\n', "fem")
    assert main(["show", str(d), str(f)]) == 0
    assert _warnings(capsys.readouterr().out) == []
