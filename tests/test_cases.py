"""Every case in cases/ runs end to end on a small setting and checks a headline number."""

import json
import shutil
import tomllib
from pathlib import Path

import pytest

from modalrub import driver
from modalrub.schema import load_case

ROOT = Path(__file__).resolve().parents[1]
CASES = sorted(p.parent.name for p in (ROOT / "cases").glob("*/case.toml"))

# Legrand et al. (2009), quoted in MODEL.md section 2: the paper's analytical critical speeds
PAPER_CRITICAL_SPEED = {("beam", 22, 3): 301.56, ("beam", 22, 4): 343.58,
                        ("beam", 22, 5): 390.37}
MOTIONS = {"damped", "sustained", "divergent", "permanent_contact"}


def _toml(data: dict) -> str:
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    return "".join(f"[{name}]\n" + "".join(f"{k} = {value(v)}\n" for k, v in table.items())
                   for name, table in data.items())


def small(case_dir: Path, tmp_path: Path) -> Path:
    """The case with a short sweep of three speeds around its analytical critical speed."""
    data = tomllib.loads((case_dir / "case.toml").read_text())
    study = data.setdefault("study", {})
    centre = 0.5 * (study.get("speed_start", 300.0) + study.get("speed_stop", 400.0))
    study.clear()
    study["speeds"] = [0.9 * centre, centre, 1.1 * centre]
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
    omega_c, omega_bd = summary["omega_c"], summary["omega_bd"]
    assert summary["critical_speed_analytic"] == pytest.approx((omega_c + omega_bd) / k)
    ref = PAPER_CRITICAL_SPEED.get((case.model.type, case.disk.n_blades, k))
    if ref is not None:
        assert summary["critical_speed_analytic"] == pytest.approx(ref, rel=0.01)
    assert [r["omega"] for r in summary["sweep"]] == pytest.approx(list(case.speeds()))
    assert {r["motion"] for r in summary["sweep"]} <= MOTIONS
    assert (case.out / "report" / "index.html").is_file()
    shutil.rmtree(case.out)
