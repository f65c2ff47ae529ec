"""The beam model's nodal-diameter diagram (docs/nodal-diameter-beam.png).

Left: the lowest natural frequency of each nodal diameter for the bladed disk and the casing
(the paper cases' beam model, calibrated defaults), with the disk frequencies the paper's
critical speeds imply (k Omega_ct - omega_c). Right: the analytical critical speed
Omega_ct = (omega_c + omega_bd) / k beside the paper's. Computation first, plotting after.

    .venv/bin/python docs/scripts/beam_diagram.py [--output docs/nodal-diameter-beam.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from modalrub.loading import load_case  # noqa: E402
from modalrub.stages._modes_beam import compute  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PAPER = {3: 301.56, 4: 343.58, 5: 390.37}  # Legrand et al. 2009, Omega_ct (docs/model.md 2)


def tables():
    case = load_case(ROOT / "cases" / "paper-n22-k4")
    disk, casing = compute(case)
    return disk.ks, disk.frequencies, casing.ks, casing.frequencies


def plot(dks, dw, cks, cw, output: Path):
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    a.plot(dks, dw, "o-", label="bladed disk (beam)")
    a.plot(cks, cw, "s-", label="casing (beam)")
    kp = np.array(sorted(PAPER))
    implied = kp * np.array([PAPER[k] for k in kp]) - np.interp(kp, cks, cw)
    a.plot(kp, implied, "kx", ms=9, mew=2, label=r"disk implied by paper: $k\Omega_{ct}-\omega_c$")
    a.set_xlabel("nodal diameter k")
    a.set_ylabel(r"$\omega$ (rad/s)")
    a.set_yscale("log")
    a.set_ylim(100, 8000)
    a.set_xlim(-0.3, 11.3)
    a.grid(alpha=0.3, which="both")
    a.legend(loc="lower right", fontsize=9)
    a.set_title("lowest frequency per nodal diameter (log scale)")
    ks = np.arange(2, min(dks.max(), cks.max()) + 1)
    ct = (np.interp(ks, cks, cw) + np.interp(ks, dks, dw)) / ks
    b.plot(ks, ct, "o-", label=r"beam model $(\omega_c+\omega_{bd})/k$")
    b.plot(kp, [PAPER[k] for k in kp], "kx", ms=9, mew=2, label="paper (Legrand et al. 2009)")
    for k, v in zip(ks, ct, strict=True):
        if k in PAPER:
            b.annotate(f"{v:.2f}", (k, v), textcoords="offset points", xytext=(8, -12),
                       fontsize=8)
    b.set_xlabel("nodal diameter k")
    b.set_ylabel(r"$\Omega_{ct}$ (rad/s)")
    b.grid(alpha=0.3)
    b.legend(loc="upper left", fontsize=9)
    b.set_title("analytical critical speed, N = 22")
    fig.tight_layout()
    fig.savefig(output, dpi=120)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--output", type=Path, default=ROOT / "docs" / "nodal-diameter-beam.png")
    args = p.parse_args()
    plot(*tables(), args.output)
    print(args.output)


if __name__ == "__main__":
    main()
