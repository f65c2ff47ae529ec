"""What the paper leaves unstated: the interaction's sensitivity to our own choices.

The blade length, the lean and the disk springs are ours (docs/calibration.md), and so are the
pulse and the run length. For each geometry variant (blade length and lean), the three disk
springs are fitted again to the paper's three critical speeds (calibrate_beam.calibrate); the
variant's case (cases/paper-n22-k4 with those keys, the default basis) then maps k = 3, 4, 5
at N = 22, mu = 0.1, over 0.85 to 1.15 Omega_ct (7 speeds bisected to 0.0125 Omega_ct where
the motion changes), as a study (its runs cached under WORK/<variant>/out/points/). The run
length is a study of its own on the nominal geometry (time.revolutions = 50, 100, 200, 400,
k = 4); the pulse is cases/paper-map-pulse's map. ``--check`` reruns the rubbing runs of each
variant, and the run nearest Omega_ct where a variant has none, with the full order
(model.type = "beam-full"). Writes docs/data/sensitivity.json and docs/studies-sensitivity.png.

    .venv/bin/python docs/scripts/sensitivity.py [--work /tmp/modalrub-sensitivity]
        [--jobs 2] [--check]
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "docs" / "scripts"))

from calibrate_beam import calibrate  # noqa: E402

VARIANTS = {"nominal": (0.2, 0.2), "lean 0.5": (0.2, 0.5), "lean 0.8": (0.2, 0.8),
            "length 0.15": (0.15, 0.2), "length 0.25": (0.25, 0.2)}  # (blade_length, lean)
STUDY = {"speed_unit": "critical", "speed_start": 0.85, "speed_stop": 1.15, "speed_count": 7,
         "adaptive": True, "refine_tolerance": 0.0125}


def write_case(directory: Path, length: float, lean: float, springs, grid: dict) -> Path:
    from tests.casefiles import toml_text

    data = tomllib.loads((ROOT / "cases" / "paper-n22-k4" / "case.toml").read_text())
    data["disk"].update(blade_length=length, lean=lean)
    data["beam"].update(root_tangential_stiffness=float(springs[0]),
                        root_rotational_stiffness=float(springs[1]),
                        coupling_stiffness=float(springs[2]))
    data["study"] = {**STUDY, "grid": grid}
    directory.mkdir(parents=True, exist_ok=True)
    text = toml_text(data)
    path = directory / "case.toml"
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)
    return directory


def run_map(directory: Path, jobs: int) -> list[dict]:
    from modalrub import driver
    from modalrub.loading import load_case

    case = load_case(directory)
    if driver.run_case(case, until="study", jobs=jobs, progress=False) != 0:
        raise SystemExit(f"{directory}: the study failed")
    return json.loads(driver.summary_path(case).read_text())["map"]


def full_order(task) -> dict:
    """The full-order verdict of one map run (its case, keys and speed)."""
    directory, row, keys = task
    from contact.sweep import run_speed
    from modalrub.grids import override
    from modalrub.loading import load_case
    from modalrub.stages._modes_beam import compute
    from modalrub.stages.simulate import settings
    from rom import full_interface

    case = override(load_case(directory), {**{k: row[k] for k in keys},
                                           "model.type": "beam-full"})
    result = run_speed(full_interface(*compute(case)), settings(case), row["omega"])
    return {"omega": row["omega"], **{k: row[k] for k in keys}, "map_motion": row["motion"],
            "full_motion": result.motion,
            "full_contact_fraction": result.stats["contact_fraction"],
            "agree": (result.motion == "damped") == (row["motion"] == "damped")}


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from post.plots import MOTION_COLORS

    names = list(results["variants"]) + [f"{n} rev" for n in results["revolutions"]]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.6), sharey=True)
    for ax, k in zip(axes, (3, 4, 5), strict=True):
        for y, name in enumerate(names):
            if name.endswith(" rev"):
                if k != 4:
                    continue
                rows = results["revolutions"][name[:-4]]
            else:
                rows = [r for r in results["variants"][name]["map"]
                        if r["model.nodal_diameter"] == k]
            for r in rows:
                ax.scatter(r["omega"] / r["critical_speed_analytic"], y, marker="s", s=40,
                           color=MOTION_COLORS[r["motion"]])
        ax.axvline(1.0, color="0.4", ls="--", lw=1)
        ax.set_title(f"N = 22, k = {k}, mu = 0.1", fontsize=10)
        ax.set_xlabel("Omega / Omega_ct")
    axes[0].set_yticks(range(len(names)), names)
    for m, c in MOTION_COLORS.items():
        axes[-1].scatter([], [], marker="s", color=c, label=m.replace("_", " "))
    axes[-1].legend(fontsize=8, loc="lower right")
    fig.suptitle("Our choices: geometry (springs recalibrated to the paper's Omega_ct) and "
                 "run length (nominal geometry, k = 4)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--work", type=Path, default=Path("/tmp/modalrub-sensitivity"))
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--check", action="store_true")
    a = p.parse_args(argv)
    results = {"variants": {}, "revolutions": {}, "checks": []}
    tasks = []
    for name, (length, lean) in VARIANTS.items():
        _, springs, _, omega_ct = calibrate(length, lean)
        d = write_case(a.work / name.replace(" ", "-"), length, lean, springs,
                       {"model.nodal_diameter": [3, 4, 5]})
        rows = run_map(d, a.jobs)
        results["variants"][name] = {"blade_length": length, "lean": lean,
                                     "springs": springs.tolist(),
                                     "omega_ct": omega_ct.tolist(), "map": rows}
        rub = [r for r in rows if r["motion"] != "damped"]
        print(f"{name}: springs {springs.tolist()}, Omega_ct {omega_ct.round(2).tolist()}, "
              f"{len(rows)} runs, {len(rub)} not damped", file=sys.stderr)
        near = min(rows, key=lambda r: abs(r["omega"] / r["critical_speed_analytic"] - 0.975))
        for r in (rub[:2] if rub else [near]):
            tasks.append((d, r, ["model.nodal_diameter"]))
    _, springs, _, _ = calibrate(*VARIANTS["nominal"])
    d = write_case(a.work / "revolutions", *VARIANTS["nominal"], springs,
                   {"time.revolutions": [50.0, 100.0, 200.0, 400.0]})
    for r in run_map(d, a.jobs):  # k = 4, the case's own
        results["revolutions"].setdefault(f"{r['time.revolutions']:g}", []).append(r)
    if a.check:
        with ProcessPoolExecutor(a.jobs) as pool:
            results["checks"] = list(pool.map(full_order, tasks))
        for c in results["checks"]:
            print(f"  check k = {c['model.nodal_diameter']} at {c['omega']:.1f} rad/s: map "
                  f"{c['map_motion']}, full order {c['full_motion']}", file=sys.stderr)
    out = ROOT / "docs" / "data" / "sensitivity.json"
    out.write_text(json.dumps(results, indent=1, default=str) + "\n")
    plot(results, ROOT / "docs" / "studies-sensitivity.png")
    print(f"wrote {out} and docs/studies-sensitivity.png", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
