"""A sweep given as fractions of the critical speed is scaled by the case's own Omega_ct."""

import json
import tomllib
from pathlib import Path

import pytest

from modalrub import driver
from modalrub.loading import load_case
from tests.casefiles import toml_text as _toml

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_relative_sweep_is_scaled_by_the_modes_critical_speed(tmp_path):
    data = tomllib.loads((ROOT / "cases" / "paper-n22-k4" / "case.toml").read_text())
    data["study"] = {"speed_unit": "critical", "speeds": [0.95, 1.0]}
    data["time"] = {"revolutions": 2.0}
    d = tmp_path / "relative"
    d.mkdir()
    (d / "case.toml").write_text(_toml(data))
    case = load_case(d)
    assert driver.run_case(case, until="simulate", jobs=1, progress=False) == 0
    s = json.loads(driver.summary_path(case).read_text())
    ct = s["critical_speed_analytic"]
    # Omega_ct of the modes stage (docs/model.md 1), within the pairs' degeneracy
    assert [r["omega"] for r in s["sweep"]] == pytest.approx([0.95 * ct, ct], rel=1e-7)


@pytest.mark.slow
def test_relative_sweep_beyond_the_rim_speed_is_refused_once_the_modes_are_known(tmp_path):
    from modalrub.checks import MAX_TIP_SPEED
    from modalrub.errors import CaseError
    from modalrub.stages import rom, simulate
    from rom import read_interface

    data = tomllib.loads((ROOT / "cases" / "paper-n22-k4" / "case.toml").read_text())
    # 20 Omega_ct ~ 6900 rad/s: a rim speed of 3300 m/s at R_b = 0.4795 m
    data["study"] = {"speed_unit": "critical", "speeds": [0.9, 20.0]}
    d = tmp_path / "fast"
    d.mkdir()
    (d / "case.toml").write_text(_toml(data))
    case = load_case(d)  # accepted: the speeds are not known yet
    assert driver.run_case(case, until="rom", jobs=1, progress=False) == 0
    face = read_interface(rom.outputs(case)[0])
    with pytest.raises(CaseError) as info:
        simulate.check(case, face, simulate.settings(case))
    assert info.value.key == "study.speeds"
    assert f"at most {MAX_TIP_SPEED:g} m/s" in str(info.value) and "20 Omega_ct" in str(info.value)
    assert not (case.out / "sim").exists()
