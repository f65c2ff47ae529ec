"""Figures of docs/contact.md from the sweeps computed by contact_sweeps.py (no solving).

Run: .venv/bin/python docs/scripts/contact_plots.py [DATA]
"""

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from contact import read_sweep  # noqa: E402
from modalrub.schema import load_case  # noqa: E402
from modalrub.stages import modes  # noqa: E402
from rom import read_modes  # noqa: E402

DATA = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/contact-docs")
CASES = ("paper-n22-k2", "paper-n22-k3", "paper-n22-k4", "paper-n22-k5", "paper-n24-k3")
MOTION_Y = {"damped": 0, "sustained": 1, "permanent_contact": 2, "divergent": 3}
COLORS = {"damped": "tab:green", "sustained": "tab:orange", "permanent_contact": "tab:purple",
          "divergent": "tab:red"}
DOCS = ROOT / "docs"


def critical(name):
    case = load_case(ROOT / "cases" / name)
    disk, casing = (read_modes(p) for p in modes.outputs(case))
    k = case.model.nodal_diameter
    return (casing.frequency(k) + disk.frequency(k)) / k


def sweeps_figure():
    variants = [("lcp", "lcp (default), mu = 0.1"), ("lagrange", "lagrange, mu = 0.1")]
    fig, axes = plt.subplots(len(CASES), 2, figsize=(12, 2.3 * len(CASES)), sharey="col")
    table = {}
    for r, name in enumerate(CASES):
        crit = critical(name)
        table[name] = {"critical_speed_analytic": crit}
        for label, text in variants:
            sw = read_sweep(DATA / name / label)
            motions = dict(zip(map(float, sw.omega), sw.motion, strict=True))
            table[name][label] = {"critical_speed_numerical": sw.critical_speed_numerical,
                                  "motions": motions}
            ax = axes[r, 0]
            ls = "-" if label == "lcp" else "--"
            ax.semilogy(sw.omega, 1e3 * sw.max_amplitude_disk, ls, color="0.4", lw=0.8)
            for w, m, a in zip(sw.omega, sw.motion, sw.max_amplitude_disk, strict=True):
                ax.semilogy(w, 1e3 * a, "o" if label == "lcp" else "s", color=COLORS[m],
                            ms=4, mfc="none" if label == "lagrange" else COLORS[m])
            ax2 = axes[r, 1]
            ax2.plot(sw.omega, sw.contact_fraction, ls, color="0.3", lw=1, label=text)
        for ax in axes[r]:
            ax.axvline(crit, color="k", lw=0.8, ls=":")
        axes[r, 0].set_ylabel(f"{name}\nmax disk tip (mm)", fontsize=8)
        axes[r, 1].set_ylabel("contact fraction", fontsize=8)
    axes[0, 1].legend(fontsize=7)
    for m, c in COLORS.items():
        axes[0, 0].plot([], [], "o", color=c, label=m)
    axes[0, 0].legend(fontsize=7, ncol=2)
    axes[-1, 0].set_xlabel("Omega (rad/s)")
    axes[-1, 1].set_xlabel("Omega (rad/s)")
    fig.suptitle("Speed sweeps of the paper cases (ROM; filled: lcp, open: lagrange; "
                 "dotted: analytical Omega_ct)")
    fig.tight_layout()
    fig.savefig(DOCS / "contact-sweeps.png", dpi=100)
    plt.close(fig)
    return table


def history_figure(path_runs, out, title):
    fig, axes = plt.subplots(3, len(path_runs), figsize=(5 * len(path_runs), 8),
                             squeeze=False, sharex="col")
    for c, (label, sw_dir, index) in enumerate(path_runs):
        sw = read_sweep(sw_dir)
        r = sw.simulation(index)
        for row, (first, names) in enumerate(((0, ("q_c1", "q_c2")), (2, ("q_b1", "q_b2")))):
            for i, name in enumerate(names):
                axes[row, c].plot(r.time, r.q[:, first + i], lw=0.5, label=name,
                                  alpha=0.8 if i else 1.0)
            axes[row, c].legend(fontsize=7, ncol=2, loc="upper right")
        axes[0, c].set_title(f"{label}: Omega = {r.omega:g} rad/s, {r.motion}", fontsize=9)
        axes[0, c].set_ylabel("casing (sqrt(kg) m)")
        axes[1, c].set_ylabel("disk (sqrt(kg) m)")
        axes[2, c].plot(r.time, 1e3 * r.gap, lw=0.4)
        axes[2, c].axhline(0, color="k", lw=0.6)
        axes[2, c].set_ylabel("blade-tip gaps g_j (mm)")
        axes[2, c].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def _merged(base, labels):
    """omega, motion, max casing amplitude, contact fraction of several sweeps, by speed."""
    rows = []
    for label in labels:
        if (base / label / "sweep.npz").exists():
            sw = read_sweep(base / label)
            rows += list(zip(sw.omega, sw.motion, sw.max_amplitude_casing,
                             sw.contact_fraction, strict=True))
    rows.sort()
    return (np.array([r[0] for r in rows]), [r[1] for r in rows],
            np.array([r[2] for r in rows]), np.array([r[3] for r in rows]))


def full_figure():
    base = DATA / "paper-n22-k4"
    crit = critical("paper-n22-k4")
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    rows = {}
    for label, parts, style in (("full-order", ("full", "full-fine"), "k-o"),
                                ("ROM lcp", ("lcp-full-grid", "lcp-full-fine-grid"), "b-s"),
                                ("ROM lagrange", ("lagrange-full-grid",
                                                  "lagrange-full-fine-grid"), "r-^")):
        omega, motion, amp, frac = _merged(base, parts)
        rows[label] = dict(zip(map(float, omega), motion, strict=True))
        axes[0].plot(omega, 1e3 * amp, style, ms=4, label=label)
        axes[1].plot(omega, frac, style, ms=4, label=label)
        axes[2].plot(omega, [MOTION_Y[m] for m in motion], style, ms=5, label=label)
    for ax in axes:
        ax.axvline(crit, color="k", lw=0.8, ls=":")
        ax.set_xlabel("Omega (rad/s)")
    axes[0].set_ylabel("max casing radial (mm)")
    axes[1].set_ylabel("contact fraction")
    axes[2].set_yticks(list(MOTION_Y.values()), list(MOTION_Y))
    axes[0].legend(fontsize=8)
    fig.suptitle("N = 22, k = 4, mu = 0.1, 20 revolutions: full-order beam reference vs ROM "
                 "(dotted: Omega_ct)")
    fig.tight_layout()
    fig.savefig(DOCS / "contact-full-sweep.png", dpi=100)
    plt.close(fig)
    return rows


if __name__ == "__main__":
    out = {}
    if (DATA / "paper-n22-k4" / "full" / "sweep.npz").exists():
        out["full"] = full_figure()
        full = read_sweep(DATA / "paper-n22-k4" / "full")
        i_sus = next((i for i, m in enumerate(full.motion) if m != "damped"), 0)
        history_figure([("full-order", DATA / "paper-n22-k4" / "full", i_sus),
                        ("ROM lcp", DATA / "paper-n22-k4" / "lcp-full-grid", i_sus),
                        ("ROM lagrange", DATA / "paper-n22-k4" / "lagrange-full-grid", i_sus)],
                       DOCS / "contact-histories-full.png",
                       "N = 22, k = 4: full-order reference and ROM at the same speed")
    if (DATA / "paper-n22-k4" / "lcp" / "sweep.npz").exists():
        out["sweeps"] = sweeps_figure()
        runs = []
        for name in ("paper-n22-k4", "paper-n24-k3"):
            for label in ("lcp", "lagrange"):
                sw = read_sweep(DATA / name / label)
                i = int(np.argmin(np.abs(sw.omega - critical(name))))
                # show a run that is not damped when the sweep has one
                i = next((j for j, m in enumerate(sw.motion) if m != "damped"), i)
                runs.append((f"{name} {label}", DATA / name / label, i))
        history_figure(runs[:2], DOCS / "contact-histories-k4.png",
                       "N = 22, k = 4, mu = 0.1, near Omega_ct (paper style)")
        history_figure(runs[2:], DOCS / "contact-histories-n24k3.png",
                       "N = 24, k = 3, mu = 0.1: near Omega_ct, or the first speed that is "
                       "not damped (paper style)")
        mu_runs = []
        for label in ("lcp-mu1", "lagrange-mu1", "lagrange-mu0.5"):
            d = DATA / "paper-n22-k4" / label
            if (d / "sweep.npz").exists():
                sw = read_sweep(d)
                out[label] = {"critical_speed_numerical": sw.critical_speed_numerical,
                              "motions": dict(zip(map(float, sw.omega), sw.motion, strict=True))}
                i = int(np.argmin(np.abs(sw.omega - critical("paper-n22-k4"))))
                mu_runs.append((f"k4 {label}", d, i))
        history_figure(mu_runs, DOCS / "contact-histories-mu.png",
                       "N = 22, k = 4 near Omega_ct, larger friction")
    print(json.dumps(out, indent=1, default=str))
