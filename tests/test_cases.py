"""Every case in cases/ runs end to end on a small setting and checks its headline numbers
against references the pipeline does not compute: the paper's table, the thin-ring formula,
stored values of the docs and the full-order reference's verdicts."""

import json
import math
import shutil
import tomllib
from pathlib import Path

import pytest

from modalrub import driver
from modalrub.loading import load_case
from tests.casefiles import toml_text as _toml

ROOT = Path(__file__).resolve().parents[1]
CASES = sorted(p.parent.name for p in (ROOT / "cases").glob("*/case.toml"))

# Omega_ct (rad/s) by case, with the relative tolerance: Legrand et al. (2009), quoted in
# docs/model.md section 2, for k = 3, 4, 5 (the beam model is calibrated to 0.02%,
# docs/calibration.md; the 2D twin must be within 1% of the paper, docs/fem.md); where the
# paper gives none, the values the docs record: k = 2 (docs/beam.md), N = 24
# (docs/calibration.md) and the 2D model's solid annulus (docs/fem.md)
CRITICAL_SPEED = {"paper-n22-k3": (301.56, 5e-4), "paper-n22-k4": (343.58, 5e-4),
                  "paper-n22-k5": (390.37, 5e-4), "paper-n22-k2": (273.38, 5e-4),
                  "paper-n24-k3": (296.77, 5e-4), "paper-n22-k4-fem": (343.58, 1e-2),
                  "paper-n22-k4-fem-annulus": (512.89, 1e-3),
                  # the study cases' own keys: the paper's for k = 3 and 4 at curvature 1;
                  # at the friction study's 70% curvature the value docs/studies.md records
                  "paper-map-curvature": (301.56, 5e-4), "paper-map-pulse": (343.58, 5e-4),
                  "paper-nk-table": (343.58, 5e-4), "paper-map-friction": (345.51, 1e-4)}

# The full-order reference (model.type = "beam-full") of cases/paper-n22-k4 at mu = 0.1 over
# 50 revolutions: docs/data/basis-n22-k4-mu0.1.json, runs.full
FULL_ORDER_MOTION = {300.0: "damped", 330.0: "sustained"}
FULL_ORDER_DATA = ROOT / "docs" / "data" / "basis-n22-k4-mu0.1.json"


def thin_ring_frequency(case, k: int) -> float:
    """The casing's k-nodal-diameter frequency of a thin ring in flexure (rad/s), closed form:
    k (k^2 - 1) / sqrt(k^2 + 1) sqrt(E I / (rho A R^4)), I / A = h^2 / 12."""
    c = case.casing
    return k * (k * k - 1) / math.sqrt(k * k + 1) * math.sqrt(
        c.young * c.thickness**2 / 12 / (c.density * c.radius**4))


def small(case_dir: Path, tmp_path: Path) -> Path:
    """The case with a short sweep of three speeds around its analytical critical speed."""
    data = tomllib.loads((case_dir / "case.toml").read_text())
    study = data.setdefault("study", {})
    centre = 0.5 * (study.get("speed_start", 300.0) + study.get("speed_stop", 400.0))
    unit, grid = study.get("speed_unit"), study.get("grid")
    study.clear()
    study["speeds"] = [0.9 * centre, centre, 1.1 * centre]
    if unit is not None:  # fractions of Omega_ct stay fractions
        study["speed_unit"] = unit
    if grid:  # a study case: the first two values of each of its keys, not refined
        study["grid"] = {key: values[:2] for key, values in grid.items()}
    data.setdefault("time", {})["revolutions"] = 5.0
    data.setdefault("outputs", {}).update(animations=False, histories=1)
    out = tmp_path / case_dir.name
    out.mkdir()
    (out / "case.toml").write_text(_toml(data))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_case_runs_end_to_end(name, tmp_path):
    case_dir = small(ROOT / "cases" / name, tmp_path)
    case = load_case(case_dir)
    if case.model.type == "fem":
        pytest.importorskip("dolfinx")
    assert driver.run_case(case, jobs=2, progress=False) == 0
    summary = json.loads(driver.summary_path(case).read_text())
    assert set(summary["stages"].values()) == {"up to date"}
    k = case.model.nodal_diameter
    # the beam is within 0.04% of the formula, the continuum within 0.6% (docs/fem.md)
    assert summary["omega_c"] == pytest.approx(thin_ring_frequency(case, k), rel=0.01)
    ref, rel = CRITICAL_SPEED[name]
    assert summary["critical_speed_analytic"] == pytest.approx(ref, rel=rel)
    ct = summary["critical_speed_analytic"] if case.study.speed_unit == "critical" else None
    assert [r["omega"] for r in summary["sweep"]] == pytest.approx(list(case.speeds(ct)))
    if case.grid:  # a study case: its (cut) map, every combination at every speed
        combos = math.prod(len(v) for v in case.grid.values())
        assert len(summary["map"]) == combos * 3
    assert (case.out / "report" / "index.html").is_file()
    shutil.rmtree(case.out)


def test_stored_full_order_verdicts_are_the_ones_quoted():
    if not FULL_ORDER_DATA.is_file():
        pytest.skip(f"{FULL_ORDER_DATA.relative_to(ROOT)} not present")
    data = json.loads(FULL_ORDER_DATA.read_text())
    assert data["settings"]["friction"] == 0.1 and data["settings"]["revolutions"] == 50.0
    full = data["runs"]["full"]
    assert {w: full[f"{w:g}"]["motion"] for w in FULL_ORDER_MOTION} == FULL_ORDER_MOTION


@pytest.mark.slow
def test_default_case_motions_match_the_full_order_reference(tmp_path):
    # the default basis and contact treatment on the paper's case, one damped and one
    # interacting speed, as long as the reference (50 revolutions: the verdicts are "high"
    # confidence; at 10 - 30 revolutions they agree too but the tail is too short to be sure)
    data = tomllib.loads((ROOT / "cases" / "paper-n22-k4" / "case.toml").read_text())
    data["study"] = {"speeds": sorted(FULL_ORDER_MOTION)}
    data["time"] = {"revolutions": 50.0}
    case_dir = tmp_path / "paper-n22-k4"
    case_dir.mkdir()
    (case_dir / "case.toml").write_text(_toml(data))
    case = load_case(case_dir)
    assert case.contact.friction == 0.1
    assert driver.run_case(case, until="simulate", jobs=2, progress=False) == 0
    rows = json.loads(driver.summary_path(case).read_text())["sweep"]
    assert {r["omega"]: r["motion"] for r in rows} == FULL_ORDER_MOTION
    assert {r["confidence"] for r in rows} == {"high"}
