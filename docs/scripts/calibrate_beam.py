"""Calibrate the beam model's free disk parameters to the paper's critical speeds.

Reproduces docs/calibration.md: with Table 1 unchanged, the blade length L and the lean fixed,
and a stiff radial root spring, the three remaining springs (root tangential, root rotational,
root-to-root coupling) are found by least squares in log space so that
Omega_ct = (omega_c + omega_bd) / k matches the paper's 301.56, 343.58, 390.37 rad/s for
k = 3, 4, 5; the result is rounded to three significant digits and checked again. The fit is
``beam.calibrate.fit_springs`` (which ``modalrub calibrate`` runs on a case).

    .venv/bin/python docs/scripts/calibrate_beam.py [--length 0.2] [--lean 0.2]
"""

from __future__ import annotations

import argparse

import numpy as np

from beam.calibrate import PAPER_KS, PAPER_TARGETS, disk_frequencies, fit_springs
from meshing.geometry import BladedDisk, Casing

KS = np.array(PAPER_KS)
PAPER = np.array(PAPER_TARGETS)  # Legrand et al. 2009, Omega_ct (docs/model.md 2)
ROOT_RADIAL = 1e9  # N/m: stiff; the lowest family is tangential blade bending


def disk(length, lean, curvature=1.0):
    return BladedDisk(n_blades=22, tip_radius=0.4795, blade_length=length,
                      blade_thickness=0.01, width=0.1, curvature=curvature, lean=lean,
                      hub_radius=0.1)


def calibrate(length: float, lean: float):
    """(casing omega_c, springs (tangential, rotational, coupling) rounded to three digits,
    omega_bd, Omega_ct) for k = 3, 4, 5 at blade length ``length`` and lean ``lean``."""
    fit = fit_springs(disk(length, lean), Casing(radius=0.4895, thickness=0.01, width=0.1),
                      ks=PAPER_KS, targets=PAPER_TARGETS, root_radial=ROOT_RADIAL)
    return fit.omega_c, np.array(fit.springs), fit.omega_bd, fit.critical_speeds


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--length", type=float, default=0.2)
    p.add_argument("--lean", type=float, default=0.2)
    args = p.parse_args()
    omega_c, springs, omega_bd, omega_ct = calibrate(args.length, args.lean)
    print("casing omega_c (rad/s):", np.round(omega_c, 2))
    print("target omega_bd (rad/s):", np.round(KS * PAPER - omega_c, 2))
    print(f"L = {args.length} m, lean = {args.lean}, root radial = {ROOT_RADIAL:g} N/m")
    print("root tangential, rotational, coupling:", ", ".join(f"{v:.3g}" for v in springs))
    for k, w, om, ref in zip(KS, omega_bd, omega_ct, PAPER, strict=True):
        print(f"k = {k}: omega_bd = {w:.2f}, Omega_ct = {om:.2f} (paper {ref}), "
              f"error {100 * (om / ref - 1):+.3f}%")
    table = disk_frequencies(disk(args.length, args.lean), springs, np.arange(12), n_nodes=10,
                             young=210e9, density=7800.0, root_radial=ROOT_RADIAL)
    print("disk k = 0..11:", np.round(table, 1))


if __name__ == "__main__":
    main()
