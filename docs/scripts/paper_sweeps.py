"""The paper cases' sweeps with the default model, as `modalrub run` computes them.

Runs each case of CASES through the driver (modes, rom, simulate: the case's own keys, so
the default basis and contact treatment), then writes docs/data/paper-sweeps.json (Omega_ct,
the motions, the tail amplitudes, the confidence flags and the numerical critical speed of
every case), docs/contact-sweeps.png, and the gaps and pair coordinates of the k = 4 case at
its first interacting speed (docs/contact-histories-gaps.png, -modal.png).

    .venv/bin/python docs/scripts/paper_sweeps.py [--jobs 2] [--redraw]

--redraw draws the figures again from docs/data/paper-sweeps.json and the cases' out/,
without running.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from modalrub import driver  # noqa: E402
from modalrub.loading import load_case  # noqa: E402

CASES = ("paper-n22-k2", "paper-n22-k3", "paper-n22-k4", "paper-n22-k5", "paper-n24-k3")
COLOURS = {"damped": "tab:green", "sustained": "tab:orange", "divergent": "tab:red",
           "permanent_contact": "tab:purple"}
ABBREV = {"damped": "d", "sustained": "S", "divergent": "D", "permanent_contact": "P"}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--redraw", action="store_true")
    a = p.parse_args(argv)
    data = ROOT / "docs" / "data" / "paper-sweeps.json"
    out = json.loads(data.read_text()) if a.redraw else run(a.jobs)
    draw(out)
    for name, c in out.items():
        motions = " ".join(f"{r['omega']:g}:{ABBREV[r['motion']]}" for r in c["sweep"])
        print(f"{name}: onset {c['critical_speed_numerical']} "
              f"(Omega_ct {c['critical_speed_analytic']:.1f}) {c['wall_seconds']:.0f}s  "
              f"{c.get('verdicts', {}).get('route', '-')}  {motions}")
    return 0


def run(jobs: int) -> dict:
    """Each case of CASES through the driver; docs/data/paper-sweeps.json written."""
    out = {}
    for name in CASES:
        case = load_case(ROOT / "cases" / name)
        t0 = time.perf_counter()
        if driver.run_case(case, until="simulate", jobs=jobs, progress=False) != 0:
            raise SystemExit(f"{name}: the run failed")
        s = json.loads(driver.summary_path(case).read_text())
        out[name] = {"n_blades": case.disk.n_blades, "k": case.model.nodal_diameter,
                     "friction": case.contact.friction, "basis": s["basis"],
                     "method": case.contact.method,
                     "critical_speed_analytic": s["critical_speed_analytic"],
                     "critical_speed_numerical": s["critical_speed_numerical"],
                     "sweep": s["sweep"], "wall_seconds": time.perf_counter() - t0,
                     "verdicts": {k: v for k, v in s.get("verdicts", {}).items()
                                  if k != "per_speed"}}
    (ROOT / "docs" / "data" / "paper-sweeps.json").write_text(json.dumps(out, indent=1))
    return out


def draw(out: dict) -> None:
    """docs/contact-sweeps.png, and the histories of the k = 4 case at its first interacting
    speed (docs/contact-histories-gaps.png, -modal.png)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.2))
    for i, c in enumerate(out.values()):
        for r in c["sweep"]:
            x = r["omega"] / c["critical_speed_analytic"]
            ax.scatter(x, i, color=COLOURS[r["motion"]], s=28,
                       facecolor="white" if r["confidence"] == "low" else COLOURS[r["motion"]])
    ax.axvline(1.0, color="k", ls=":", lw=0.8)
    ax.set_yticks(range(len(out)), [f"N = {c['n_blades']}, k = {c['k']}\n"
                                    f"$\\Omega_{{ct}}$ = {c['critical_speed_analytic']:.1f}"
                                    for c in out.values()], fontsize=8)
    ax.set_xlabel(r"$\Omega / \Omega_{ct}$")
    for m, col in COLOURS.items():
        ax.scatter([], [], color=col, label=m.replace("_", " "))
    ax.legend(fontsize=8, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.18))
    routes = {c.get("verdicts", {}).get("route") for c in out.values()}
    model = ("the full order, exact propagator at 800 steps per passage" if routes == {"direct"}
             else "see docs/data/paper-sweeps.json's verdicts")
    ax.set_title(f"paper cases as modalrub run gives them (rom.basis = \"auto\": {model};\n"
                 "exact multipliers, mu = 0.1, 200 revolutions); hollow: near a threshold",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "contact-sweeps.png", dpi=110)
    # histories of the k = 4 case at its first interacting speed, in the report's style
    import post
    from contact import read_sweep

    sweep = read_sweep(ROOT / "cases" / "paper-n22-k4" / "out")
    hit = [i for i, m in enumerate(sweep.motion) if m != "damped"]
    if hit:
        run = sweep.simulation(hit[0])
        post.plot_gaps(run, clearance=0.01).savefig(ROOT / "docs" / "contact-histories-gaps.png",
                                                    dpi=100)
        post.plot_modal_coordinates(run).savefig(ROOT / "docs" /
                                                 "contact-histories-modal.png", dpi=100)


if __name__ == "__main__":
    raise SystemExit(main())
