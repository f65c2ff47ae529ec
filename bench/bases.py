"""Speed against accuracy of the reduced bases, from the sweeps of docs/scripts/basis_study.py.

Reads the study files (docs/data/basis-*.json: one per case and friction, every basis and
the full-order reference on the same speeds), prints one JSON line per basis configuration
(``--json``): its verdict agreement with the reference (damped against interacting, and the
motion class), mean contact-fraction and tail-amplitude errors, mean CPU seconds per speed
and the ratio to the reference's; with ``--chart FILE`` it draws accuracy against cost with
the Pareto front and the default marked; with ``--table`` it prints the per-speed verdicts as
markdown. Missing runs are computed first by the study script (see its docstring).

    .venv/bin/python bench/bases.py --json [--chart docs/basis-chart.png] [--table]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "data"
SWEEPS = ("basis-n22-k4-mu0.1", "basis-n22-k3-mu0.1", "basis-n22-k4-mu0.5",
          "basis-n22-k3-mu0.5")
DEFAULT = "craig-bampton-0"  # Craig-Bampton, no fixed modes: the cheap basis of the default "auto"
_ABBREV = {"damped": "d", "sustained": "S", "divergent": "D", "permanent_contact": "P"}


def _load(name):
    path = DATA / f"{name}.json"
    if not path.exists():
        return None
    return json.loads(path.read_text())


def summarise(sweeps=SWEEPS, clearance=0.01):
    """Per configuration: agreement and errors against "full", summed over the sweeps."""
    rows = {}
    for name in sweeps:
        data = _load(name)
        if data is None:
            continue
        runs = data["runs"]
        ref = runs.get("full", {})
        for config, speeds in runs.items():
            r = rows.setdefault(config, {"config": config, "speeds": 0, "interaction": 0,
                                         "motion": 0, "cf_error": [], "tail_error": [],
                                         "cpu": [], "ref_cpu": [], "sweeps": [],
                                         "interacting": 0, "found": 0})
            if name not in r["sweeps"]:
                r["sweeps"].append(name)
            for w, x in speeds.items():
                y = ref.get(w)
                if y is None:
                    continue
                r["speeds"] += 1
                r["interaction"] += (x["motion"] == "damped") == (y["motion"] == "damped")
                if y["motion"] != "damped":
                    r["interacting"] += 1
                    r["found"] += x["motion"] != "damped"
                r["motion"] += x["motion"] == y["motion"]
                r["cf_error"].append(abs(x["contact_fraction"] - y["contact_fraction"]))
                r["tail_error"].append(abs(x["tail_amplitude"] - y["tail_amplitude"])
                                       / clearance)
                r["cpu"].append(x["cpu_seconds"])
                r["ref_cpu"].append(y["cpu_seconds"])
                r["modes"] = x["modes"]
                r["method"] = x.get("method", "")
    out = []
    for r in rows.values():
        if not r["speeds"]:
            continue
        cpu = float(np.mean(r["cpu"]))
        out.append({"config": r["config"], "modes": r["modes"], "method": r["method"],
                    "sweeps": r["sweeps"], "speeds": r["speeds"],
                    "interaction_agreement": r["interaction"] / r["speeds"],
                    "interaction_disagreements": r["speeds"] - r["interaction"],
                    "interacting_speeds_found": f"{r['found']}/{r['interacting']}",
                    "motion_agreement": r["motion"] / r["speeds"],
                    "contact_fraction_error": float(np.mean(r["cf_error"])),
                    "tail_amplitude_error_per_clearance": float(np.mean(r["tail_error"])),
                    "cpu_seconds_per_speed": cpu,
                    "cost_vs_reference": cpu / float(np.mean(r["ref_cpu"])),
                    "default": r["config"] == DEFAULT})
    return sorted(out, key=lambda r: r["cpu_seconds_per_speed"])


def pareto(rows):
    """Configurations that no other beats on both cost and interaction agreement."""
    front = []
    for r in rows:
        if not any(o["cpu_seconds_per_speed"] <= r["cpu_seconds_per_speed"]
                   and o["interaction_agreement"] >= r["interaction_agreement"]
                   and (o["cpu_seconds_per_speed"] < r["cpu_seconds_per_speed"]
                        or o["interaction_agreement"] > r["interaction_agreement"])
                   for o in rows):
            front.append(r["config"])
    return front


def chart(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    front = set(pareto(rows))
    fig, (ax, key) = plt.subplots(1, 2, figsize=(12, 5.2),
                                  gridspec_kw={"width_ratios": [2.2, 1]})
    colours = {"pair": "tab:grey", "cutoff": "tab:blue", "family": "tab:orange",
               "craig": "tab:green", "full": "black"}
    lines = []
    for i, r in enumerate(rows, start=1):
        c = colours.get(r["config"].split("-")[0], "tab:purple")
        x, y = r["cpu_seconds_per_speed"], 100 * r["interaction_agreement"]
        ax.scatter(x, y, s=110 if r["default"] else 45, color=c, zorder=3,
                   edgecolor="red" if r["default"] else "none", linewidth=2)
        ax.annotate(str(i), (x, y), textcoords="offset points", fontsize=7.5,
                    xytext=(5, 3 + 7 * (i % 2)), color=c)
        lines.append((c, f"{i:2d}  {r['config']}, {r['modes']} modes: "
                         f"{r['interaction_disagreements']} wrong of {r['speeds']}, "
                         f"{r['interacting_speeds_found']} interacting found"
                         + ("  (default)" if r["default"] else "")
                         + ("  *" if r["config"] in front else "")))
    pts = sorted((r["cpu_seconds_per_speed"], 100 * r["interaction_agreement"])
                 for r in rows if r["config"] in front)
    ax.plot([p[0] for p in pts], [p[1] for p in pts], color="red", lw=1, ls="--",
            label="Pareto front (*)", zorder=2)
    ax.set_xscale("log")
    ax.set_xlabel("CPU seconds per speed (mean over the sweeps)")
    ax.set_ylabel("speeds whose damped / interacting verdict\nmatches the full order (%)")
    ax.set_title("Reduced bases against the full-order beam model:\nverdict accuracy against "
                 "cost (N = 22, k = 3 and 4, mu = 0.1 and 0.5)", fontsize=9)
    ax.scatter([], [], s=110, color="tab:green", edgecolor="red", linewidth=2,
               label=f"default ({DEFAULT})")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    key.axis("off")
    for j, (c, text) in enumerate(lines):
        key.text(0.0, 1.0 - j * 0.06, text, color=c, fontsize=7, family="monospace",
                 transform=key.transAxes, va="top")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table(sweep, configs=None) -> str:
    data = _load(sweep)
    runs = data["runs"]
    speeds = sorted({float(w) for r in runs.values() for w in r})
    kinds = ("full", "pair", "family", "cutoff", "craig-bampton")

    def order(c):
        kind = next(i for i, k in enumerate(kinds) if c.startswith(k))
        modes = next(iter(runs[c].values()))["modes"]
        return kind, modes, c

    configs = configs or sorted(runs, key=order)
    head = "| basis (modes) | " + " | ".join(f"{w:g}" for w in speeds) + " |"
    lines = [head, "|---" * (len(speeds) + 1) + "|"]
    for c in configs:
        if c not in runs:
            continue
        cells = []
        for w in speeds:
            x = runs[c].get(f"{w:g}")
            cells.append("." if x is None else _ABBREV[x["motion"]]
                         + ("?" if x["confidence"] == "low" else ""))
        modes = next(iter(runs[c].values()))["modes"]
        lines.append(f"| {c} ({modes}) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="one JSON line per configuration")
    p.add_argument("--chart", default="", help="write the chart to this PNG")
    p.add_argument("--table", action="store_true", help="markdown verdict tables")
    a = p.parse_args(argv)
    rows = summarise()
    if not rows:
        print("no study data in docs/data/ (run docs/scripts/basis_study.py)", file=sys.stderr)
        return 1
    front = pareto(rows)
    for r in rows:
        r["pareto"] = r["config"] in front
        if a.json:
            print(json.dumps(r))
    if a.chart:
        chart(rows, a.chart)
    if a.table:
        for s in SWEEPS:
            if _load(s) is not None:
                print(f"\n{s}\n")
                print(table(s))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
