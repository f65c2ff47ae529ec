"""Interaction through the 2D twin: its sweep beside the beam case's, and how it moves with
the mesh (docs/fem.md).

1. cases/paper-n22-k4 (beam model) and cases/paper-n22-k4-fem (its 2D twin), each with its
   own keys (the default basis and contact treatment, 21 speeds, 200 revolutions), run
   through the driver in scratch copies: the verdict at every speed, the onsets (lowest
   speed not damped) and the numerical critical speeds.
2. The twin at three meshes (every fem element size scaled by s = 1.5, 1, 0.7), 50
   revolutions at the speeds of MESH_SPEEDS: Omega_ct, the ROM's size and its verdicts.

Writes docs/data/fem-twin-sweep.json and docs/fem-twin-sweep.png and prints the tables.

    .venv/bin/python docs/scripts/fem_twin_sweep.py [--jobs 2] [--parts sweeps,meshes]

Each part updates the JSON as it ends (part 1 about 6 minutes, part 2 about 6 on 2 cores).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from modalrub import driver  # noqa: E402
from modalrub.loading import load_case  # noqa: E402

BEAM, TWIN = "paper-n22-k4", "paper-n22-k4-fem"
MESH_SCALES = (1.5, 1.0, 0.7)
MESH_SPEEDS = [310.0, 320.0, 325.0, 330.0, 335.0, 340.0, 345.0, 350.0, 360.0, 385.0]
MESH_REVOLUTIONS = 50.0
COLOURS = {"damped": "tab:green", "sustained": "tab:orange", "divergent": "tab:red",
           "permanent_contact": "tab:purple"}
SHORT = {"damped": "d", "sustained": "S", "divergent": "D", "permanent_contact": "P"}


def _run(case, tmp: Path, name: str, jobs: int) -> dict:
    """Run a case in a scratch directory through the driver; its summary and wall time."""
    d = tmp / name
    d.mkdir()
    shutil.copy(case.path, d / "case.toml")
    case = case.replace(path=d / "case.toml")
    t0 = time.perf_counter()
    if driver.run_case(case, until="simulate", jobs=jobs, progress=False) != 0:
        raise SystemExit(f"{name}: the run failed")
    s = json.loads(driver.summary_path(case).read_text())
    return {"summary": s, "wall_seconds": time.perf_counter() - t0}


def _row(s: dict) -> dict:
    return {"critical_speed_analytic": s["critical_speed_analytic"],
            "critical_speed_numerical": s["critical_speed_numerical"], "basis": s["basis"],
            "sweep": [{k: r[k] for k in ("omega", "motion", "tail_amplitude", "confidence",
                                         "contact_fraction") if k in r} for r in s["sweep"]]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--parts", default="sweeps,meshes",
                   help="comma-separated: sweeps (part 1), meshes (part 2); none: only the "
                        "tables and the figure from the stored JSON")
    a = p.parse_args(argv)
    parts = set(a.parts.split(","))
    data = ROOT / "docs" / "data" / "fem-twin-sweep.json"
    out = json.loads(data.read_text()) if data.is_file() else {"sweeps": {}, "meshes": []}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name in (BEAM, TWIN) if "sweeps" in parts else ():
            r = _run(load_case(ROOT / "cases" / name), tmp, name, a.jobs)
            out["sweeps"][name] = dict(_row(r["summary"]), wall_seconds=r["wall_seconds"])
            print(f"{name}: {r['wall_seconds']:.0f} s", file=sys.stderr)
            data.write_text(json.dumps(out, indent=1) + "\n")
        if "meshes" in parts:
            out["meshes"] = []
            base = load_case(ROOT / "cases" / TWIN)
            for scale in MESH_SCALES:
                f = base.fem
                fem = dataclasses.replace(
                    f, disk_mesh_size=f.disk_mesh_size * scale,
                    blade_mesh_size=f.blade_mesh_size * scale,
                    casing_mesh_size=f.casing_mesh_size * scale)
                study = dataclasses.replace(base.study, speeds=MESH_SPEEDS)
                time_ = dataclasses.replace(base.time, revolutions=MESH_REVOLUTIONS)
                case = base.replace(fem=fem, study=study, time=time_)
                d = tmp / f"mesh-{scale:g}"
                d.mkdir()
                case = case.replace(path=d / "case.toml")
                t0 = time.perf_counter()
                if driver.run_case(case, until="simulate", jobs=a.jobs, progress=False) != 0:
                    raise SystemExit(f"mesh scale {scale}: the run failed")
                s = json.loads(driver.summary_path(case).read_text())
                out["meshes"].append(dict(_row(s), scale=scale, mesh=s.get("mesh"),
                                          wall_seconds=time.perf_counter() - t0))
                data.write_text(json.dumps(out, indent=1) + "\n")
                print(f"mesh {scale:g}: {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    _tables(out)
    _figure(out, ROOT / "docs" / "fem-twin-sweep.png")
    return 0


def _onset(sweep) -> str:
    hit = [r["omega"] for r in sweep if r["motion"] != "damped"]
    return f"{min(hit):g}" if hit else "none"


def _tables(out: dict) -> None:
    b, t = out["sweeps"][BEAM], out["sweeps"][TWIN]
    print("| Omega (rad/s) | beam | twin |")
    print("|---|---|---|")
    for rb, rt in zip(b["sweep"], t["sweep"], strict=True):
        print(f"| {rb['omega']:g} | {rb['motion']} | {rt['motion']} |")
    agree = sum(rb["motion"] == rt["motion"] for rb, rt in zip(b["sweep"], t["sweep"],
                                                               strict=True))
    print(f"\nagreement {agree}/{len(b['sweep'])}; onset beam {_onset(b['sweep'])}, twin "
          f"{_onset(t['sweep'])} rad/s; Omega_ct beam {b['critical_speed_analytic']:.2f}, "
          f"twin {t['critical_speed_analytic']:.2f}; numerical critical speed beam "
          f"{b['critical_speed_numerical']}, twin {t['critical_speed_numerical']}; wall "
          f"beam {b['wall_seconds']:.0f} s, twin {t['wall_seconds']:.0f} s\n")
    if out["meshes"]:
        speeds = [r["omega"] for r in out["meshes"][0]["sweep"]]
        print("| mesh scale | disk nodes | Omega_ct | modes | "
              + " | ".join(f"{w:g}" for w in speeds) + " |")
        print("|---" * (4 + len(speeds)) + "|")
        for m in out["meshes"]:
            nodes = (m["mesh"] or {}).get("disk", {}).get("nodes", "-")
            print(f"| {m['scale']:g} | {nodes} | {m['critical_speed_analytic']:.2f} | "
                  f"{m['basis']['modes']} | "
                  + " | ".join(SHORT[r["motion"]] for r in m["sweep"]) + " |")


def _figure(out: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [(f"beam ({BEAM}), 200 rev", out["sweeps"][BEAM]),
            (f"2D twin ({TWIN}), 200 rev", out["sweeps"][TWIN])]
    rows += [(f"twin, mesh x{m['scale']:g}, {MESH_REVOLUTIONS:g} rev", m) for m in out["meshes"]]
    fig, ax = plt.subplots(figsize=(9, 1.4 + 0.55 * len(rows)), layout="constrained")
    for i, (_, data) in enumerate(rows):
        y = len(rows) - 1 - i
        for r in data["sweep"]:
            ax.scatter(r["omega"], y, s=60, marker="s", color=COLOURS[r["motion"]],
                       facecolor="white" if r.get("confidence") == "low"
                       else COLOURS[r["motion"]])
        ax.plot([data["critical_speed_analytic"]] * 2, [y - 0.35, y + 0.35], color="k", lw=1)
    ax.set_yticks(range(len(rows)), [r[0] for r in rows][::-1])
    ax.set_xlabel("rotation speed Omega (rad/s); black tick: Omega_ct of the row's model")
    ax.set_ylim(-0.7, len(rows) - 0.3)
    for motion, colour in COLOURS.items():
        ax.scatter([], [], marker="s", color=colour, label=motion.replace("_", " "))
    ax.scatter([], [], marker="s", color="grey", facecolor="white", label="low confidence")
    fig.legend(loc="outside lower center", ncol=5, frameon=False, fontsize=9)
    ax.grid(axis="x", alpha=0.3)
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    raise SystemExit(main())
