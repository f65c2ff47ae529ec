"""The paper's parameter studies as maps: figures, tables and full-order checks for docs/studies.md.

Reads the maps of the study cases (cases/paper-map-friction, paper-map-curvature,
paper-map-pulse, paper-nk-table: ``modalrub run CASE --jobs 2`` computes them, each run
cached under the case's out/points/), draws each map (post.plot_study_map) into
docs/studies-<name>.png, the pulse map's threshold curve (the smallest starting pulse that
leaves a sustained or divergent motion, at each speed) into docs/studies-pulse-threshold.png,
and with ``--check`` runs a few points of each map again with the full-order reference
(model.type = "beam-full": every beam mode, exact multipliers, the same keys and speed) and
compares the verdicts. Writes docs/data/studies.json (the per-value motion intervals, the
checks, the study counts).

    .venv/bin/python docs/scripts/studies.py [--check] [--jobs 2]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

MAPS = ("paper-map-friction", "paper-map-curvature", "paper-map-pulse", "paper-nk-table")
DOCS = ROOT / "docs"


def load(name: str) -> tuple[object, dict]:
    """(case, summary) of a study case whose study stage is up to date."""
    from modalrub import driver
    from modalrub.loading import load_case

    case = load_case(ROOT / "cases" / name)
    path = driver.summary_path(case)
    if not path.is_file():
        raise SystemExit(f"{name}: no results (run: modalrub run cases/{name} --jobs 2)")
    summary = json.loads(path.read_text())
    if summary.get("stages", {}).get("study") != "up to date" or "map" not in summary:
        raise SystemExit(f"{name}: the study is not up to date (run: modalrub run "
                         f"cases/{name} --jobs 2)")
    return case, summary


def intervals(rows: list[dict], keys: list[str]) -> list[dict]:
    """Per combination of the varied keys: Omega_ct and the speeds (as fractions of it) of
    each motion, in order."""
    out = {}
    for r in rows:
        combo = tuple(r[k] for k in keys)
        out.setdefault(combo, []).append(r)
    result = []
    for combo, line in out.items():
        line.sort(key=lambda r: r["omega"])
        ct = line[0]["critical_speed_analytic"]
        result.append({**dict(zip(keys, combo, strict=True)), "critical_speed_analytic": ct,
                       "runs": len(line),
                       "motions": [[r["omega"] / ct, r["motion"], r["contact_fraction"]]
                                   for r in line]})
    return result


def threshold(rows: list[dict]) -> list[tuple[float, float | None]]:
    """The pulse map's threshold: at each speed computed for every reach (as a fraction of
    Omega_ct), the smallest reach whose run is not damped (None: damped at every reach)."""
    reaches = sorted({r["excitation.pulse_reach"] for r in rows})
    by = {}
    for r in rows:
        by.setdefault(round(r["omega"] / r["critical_speed_analytic"], 6), {})[
            r["excitation.pulse_reach"]] = r["motion"]
    out = []
    for x in sorted(by):
        if len(by[x]) < len(reaches):
            continue  # a refined speed some reaches do not have
        hit = [a for a in reaches if by[x][a] != "damped"]
        out.append((x, min(hit) if hit else None))
    return out


def plot_threshold(points, rows, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from post.plots import MOTION_COLORS

    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for r in rows:
        ax.scatter(r["omega"] / r["critical_speed_analytic"], r["excitation.pulse_reach"],
                   s=14, color=MOTION_COLORS[r["motion"]], zorder=2)
    xs = [x for x, a in points]
    ys = [a if a is not None else math.nan for _, a in points]
    ax.step(xs, ys, where="mid", color="k", lw=1.6, zorder=3,
            label="smallest pulse that starts a sustained or divergent motion")
    for m in dict.fromkeys(r["motion"] for r in rows):
        ax.scatter([], [], s=14, color=MOTION_COLORS[m], label=m.replace("_", " "))
    ax.axvline(1.0, color="0.4", ls="--", lw=1)
    ax.set_xlabel("Omega / Omega_ct")
    ax.set_ylabel("pulse reach (free casing peak, clearances)")
    ax.set_title("N = 22, k = 4, mu = 0.1: how hard a kick starts the interaction", fontsize=10)
    ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def check_points(name: str, rows: list[dict], keys: list[str]) -> list[dict]:
    """A few points of a map to rerun with the full order: the lowest-key rubbing run, its
    nearest damped neighbour in speed, and the run nearest Omega_ct at the other end of the
    key's range."""
    rub = [r for r in rows if r["motion"] != "damped"]
    picks = []
    if rub:
        first = min(rub, key=lambda r: (tuple(r[k] for k in keys), r["omega"]))
        picks.append(first)
        same = [r for r in rows if r["motion"] == "damped"
                and all(r[k] == first[k] for k in keys)]
        if same:
            picks.append(min(same, key=lambda r: abs(r["omega"] - first["omega"])))
    last = max(rows, key=lambda r: (tuple(r[k] for k in keys),
                                    -abs(r["omega"] / r["critical_speed_analytic"] - 1)))
    picks.append(last)
    seen, out = set(), []
    for r in picks:
        if r["point"] not in seen:
            seen.add(r["point"])
            out.append({"case": name, **{k: r[k] for k in keys}, "omega": r["omega"],
                        "motion": r["motion"], "contact_fraction": r["contact_fraction"]})
    return out


def full_order(point: dict) -> dict:
    """The full-order verdict of one map point (the case with the point's keys and
    model.type = "beam-full", at the point's speed)."""
    from contact.sweep import run_speed
    from modalrub.grids import override
    from modalrub.loading import load_case
    from modalrub.stages._modes_beam import compute
    from modalrub.stages.simulate import settings
    from rom import full_interface

    case = load_case(ROOT / "cases" / point["case"])
    values = {k: v for k, v in point.items() if "." in k}
    case = override(case, {**values, "model.type": "beam-full"})
    t0 = time.process_time()
    face = full_interface(*compute(case))
    result = run_speed(face, settings(case), point["omega"])
    return {**point, "full_motion": result.motion,
            "full_contact_fraction": result.stats["contact_fraction"],
            "agree": (result.motion == "damped") == (point["motion"] == "damped"),
            "full_cpu_seconds": time.process_time() - t0}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="rerun a few points with beam-full")
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    from post.plots import plot_study_map

    data = {"maps": {}, "checks": []}
    todo = []
    for name in MAPS:
        case, summary = load(name)
        rows, keys = summary["map"], list(case.grid)
        short = name.removeprefix("paper-").removeprefix("map-")
        fig = plot_study_map(rows, keys, title=f"{name}: {summary['study'].get('runs', '?')} "
                             "runs")
        fig.savefig(DOCS / f"studies-{short}.png", dpi=100)
        data["maps"][name] = {"keys": keys, "study": summary["study"],
                              "lines": intervals(rows, keys)}
        if name == "paper-map-pulse":
            points = threshold(rows)
            plot_threshold(points, rows, DOCS / "studies-pulse-threshold.png")
            data["maps"][name]["threshold"] = points
        todo += check_points(name, rows, keys)
        print(f"{name}: {len(rows)} runs, figure docs/studies-{short}.png", file=sys.stderr)
    if a.check:
        with ProcessPoolExecutor(a.jobs) as pool:
            for r in pool.map(full_order, todo):
                data["checks"].append(r)
                print(f"  check {r['case']} {r['omega']:.1f} rad/s: map {r['motion']}, full "
                      f"order {r['full_motion']} ({r['full_cpu_seconds']:.0f} s)",
                      file=sys.stderr)
    out = DOCS / "data" / "studies.json"
    if not a.check and out.is_file():  # keep the checks of an earlier --check
        data["checks"] = json.loads(out.read_text()).get("checks", [])
    out.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
