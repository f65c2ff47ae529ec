"""Errors by class: what the user gave (exit 2), the environment or a stored file (exit 1),
and a bug (exit 1, reported as an internal error with where it was raised), each one line."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from modalrub import cli, driver
from modalrub.errors import CaseError, InputError
from modalrub.loading import load_case
from modalrub.stages import Stage, _modes_beam, modes, simulate

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "cases" / "paper-n22-k4"


@pytest.fixture
def paper(tmp_path):
    """A copy of the paper's case (its directory)."""
    d = tmp_path / "paper"
    d.mkdir()
    shutil.copy(PAPER / "case.toml", d / "case.toml")
    return d


def _stderr_lines(capsys) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


def test_a_shape_bug_inside_a_stage_is_an_internal_error(paper, monkeypatch, capsys):
    def broken(structure, **kw):
        return np.zeros(3) + np.zeros(4)  # a shape bug deep inside the numerics

    monkeypatch.setattr(_modes_beam, "nodal_diameter_modes", broken)
    monkeypatch.delenv("MODALRUB_TRACEBACK", raising=False)
    assert cli.main(["run", str(paper), "--until", "modes"]) == 1
    err = _stderr_lines(capsys)
    assert len(err) == 1, err
    assert err[0].startswith(
        "modalrub: paper: modes: internal error: ValueError: operands could not be broadcast "
        "together with shapes (3,) (4,)  (at tests/modalrub/test_errors.py:")
    assert err[0].endswith("; set MODALRUB_TRACEBACK=1 for the traceback)")
    assert not modes.outputs(load_case(paper))[0].exists()


def test_an_index_error_inside_a_stage_is_an_internal_error(paper, monkeypatch, capsys):
    def broken(structure, **kw):
        return [][0]

    monkeypatch.setattr(_modes_beam, "nodal_diameter_modes", broken)
    monkeypatch.delenv("MODALRUB_TRACEBACK", raising=False)
    assert driver.run_case(load_case(paper), until="modes", progress=False) == 1
    err = _stderr_lines(capsys)
    assert len(err) == 1 and err[0].startswith(
        "modalrub: paper: modes: internal error: IndexError: list index out of range (at "
        "tests/modalrub/test_errors.py:"), err


def test_a_stage_raising_case_error_exits_2(paper, monkeypatch, capsys):
    def refuses(structure, **kw):
        raise CaseError(paper / "case.toml", "beam.blade_nodes", "expected more nodes")

    monkeypatch.setattr(_modes_beam, "nodal_diameter_modes", refuses)
    assert cli.main(["run", str(paper), "--until", "modes"]) == 2
    assert _stderr_lines(capsys) == [
        f"modalrub: paper: modes: {paper / 'case.toml'}: beam.blade_nodes: expected more nodes"]


def test_a_bad_key_in_the_case_file_exits_2_in_one_line(paper):
    text = (paper / "case.toml").read_text()
    (paper / "case.toml").write_text(text.replace("clearance = 0.01", "clearence = 0.01"))
    res = subprocess.run([sys.executable, "-m", "modalrub.cli", "run", str(paper)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        f"modalrub: {paper / 'case.toml'}: contact.clearence: unknown key (did you mean "
        "'clearance'?)"]
    assert sorted(p.name for p in paper.iterdir()) == ["case.toml"]


def test_a_damaged_rom_file_is_one_line_exit_1(paper, monkeypatch, capsys):
    def junk(case, *, jobs=1, progress=False):
        path = case.out / "rom.npz"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"PK\x03\x04 not a zip archive")
        return {}

    rom = Stage(name="rom", sections=("rom",), packages=(), inputs=lambda case: [],
                outputs=lambda case: [case.out / "rom.npz"], run=junk)
    monkeypatch.setattr(driver, "stages_for", lambda case: [rom, simulate.STAGE])
    assert cli.main(["run", str(paper)]) == 1
    err = _stderr_lines(capsys)
    assert len(err) == 1, err
    assert err[0].startswith(f"modalrub: paper: simulate: {paper / 'out' / 'rom.npz'}: not a "
                             "readable modal interface file (")
    assert "internal error" not in err[0]


def test_a_damaged_modes_file_read_by_the_command_line_exits_1(paper, capsys):
    case = load_case(paper)
    for path in modes.outputs(case):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"junk")
    assert cli.main(["export", str(paper)]) == 1
    err = _stderr_lines(capsys)
    # the file's own words (numpy's, "pickled data", changed between its versions)
    assert err == [f"modalrub: {modes.outputs(case)[0]}: not a readable modes file (not an "
                   ".npz archive)"]


def test_bad_export_arguments_exit_2(paper, capsys):
    assert cli.main(["export", str(paper), "--frames", "0"]) == 2
    assert _stderr_lines(capsys) == ["modalrub: --frames: expected a positive integer, got 0"]
    assert cli.main(["export", str(paper)]) == 2  # nothing to export yet
    assert _stderr_lines(capsys) == [
        f"modalrub: {paper / 'out'}: no modes yet (run: modalrub run {paper} --until modes)"]


def test_a_bug_on_the_command_line_is_an_internal_error(monkeypatch, capsys):
    def broken():
        raise KeyError("casing")

    monkeypatch.setattr(cli, "reference_markdown", broken)
    monkeypatch.delenv("MODALRUB_TRACEBACK", raising=False)
    assert cli.main(["schema"]) == 1
    err = _stderr_lines(capsys)
    assert len(err) == 1 and err[0].startswith(
        "modalrub: internal error: KeyError: 'casing' (at tests/modalrub/test_errors.py:"), err
    monkeypatch.setenv("MODALRUB_TRACEBACK", "1")
    with pytest.raises(KeyError):
        cli.main(["schema"])


def test_the_driver_refusals_are_input_errors(paper):
    case = load_case(paper)
    with pytest.raises(InputError, match="unknown stage 'nope'"):
        driver.run_cases([case], until="nope")
    with pytest.raises(InputError, match="the study stage is not part of"):
        driver.run_cases([case], until="study")
    (paper / "out").mkdir()
    with pytest.raises(InputError, match="not made by modalrub"):
        driver.clean(case)
