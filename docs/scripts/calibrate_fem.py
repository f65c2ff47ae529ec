"""Calibrate the laced disk of the 2D model to the calibrated beam model (docs/fem.md).

The beam model's disk is a spring network fitted to the paper's critical speeds
(docs/calibration.md). The 2D twin keeps every [disk] value the beam case has (Table 1, the
blade length, lean and curvature: the same blade line) and chooses the four numbers of its
compliant disk, the shank thickness, the lacing ring's radius and thickness and the hub
radius, by least squares in log space on the relative differences of the lowest disk
frequency by nodal diameter, k = 2 .. 10, against the beam model's (k = 3, 4, 5, the paper's
critical speeds, weighted three times). The result is rounded (0.1 mm, 0.01 mm for the ring)
and checked again, with the casing's critical speeds Omega_ct = (omega_c + omega_bd) / k.

    .venv/bin/python docs/scripts/calibrate_fem.py            # about two minutes
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fem import Material, cyclic_modes  # noqa: E402
from meshing.mesh import disk_sector_mesh  # noqa: E402
from modalrub.schema import load_case  # noqa: E402
from modalrub.stages import _modes_beam, geometry  # noqa: E402

KS = np.arange(2, 11)
WEIGHT = np.where(np.isin(KS, (3, 4, 5)), 3.0, 1.0)
PAPER_CT = {3: 301.56, 4: 343.58, 5: 390.37}  # Legrand et al. 2009 (docs/model.md 2)
KEYS = ("shank_thickness", "ring_radius", "ring_thickness", "hub_radius")
ROUND = (1e-4, 1e-4, 1e-5, 1e-4)  # m
LOW, HIGH = (1e-3, 0.15, 1e-4, 0.05), (0.0099, 0.275, 5e-3, 0.2)  # m, the search box


def fem_disk_frequencies(case, **disk):
    """Lowest disk frequency for k in KS of ``case`` with its [disk] values replaced."""
    case = case.replace(disk=dataclasses.replace(case.disk, **disk))
    d, f = case.disk, case.fem
    geo, _ = geometry(case)
    sector = disk_sector_mesh(geo, mesh_size=f.disk_mesh_size, blade_mesh_size=f.blade_mesh_size,
                              order=f.element_order, corner_refinement=f.corner_refinement)
    mat = Material(young=d.young, poisson=d.poisson, density=d.density, width=d.width)
    return cyclic_modes(sector, material=mat, ks=KS, k=int(KS[0]), clamp="hub").omega[:, 0]


def main():
    fem_case = load_case(ROOT / "cases" / "paper-n22-k4-fem")
    beam_case = load_case(ROOT / "cases" / "paper-n22-k4")
    disk_beam, casing_beam = _modes_beam.compute(beam_case)
    target = np.array([disk_beam.frequency(int(k)) for k in KS])
    start = np.array([getattr(fem_case.disk, key) for key in KEYS])
    t0 = time.perf_counter()

    def residual(logx):
        try:
            w = fem_disk_frequencies(fem_case, **dict(zip(KEYS, np.exp(logx), strict=True)))
        except ValueError:  # a geometry that does not close (the ring beyond the root)
            return np.full(KS.size, 10.0)
        return WEIGHT * (w / target - 1)

    fit = least_squares(residual, np.log(start), diff_step=0.02, max_nfev=80,
                        bounds=(np.log(LOW), np.log(HIGH)))
    found = np.exp(fit.x)
    rounded = np.round(found / ROUND) * ROUND
    omega = fem_disk_frequencies(fem_case, **dict(zip(KEYS, rounded, strict=True)))
    print(f"fit: {fit.nfev} evaluations, {time.perf_counter() - t0:.0f} s; from "
          + ", ".join(f"{k} = {v:.5g}" for k, v in zip(KEYS, start, strict=True)))
    print("found:   " + ", ".join(f"{k} = {v:.6g}" for k, v in zip(KEYS, found, strict=True)))
    print("rounded: " + ", ".join(f"{k} = {v:.5g}" for k, v in zip(KEYS, rounded, strict=True)))
    print("| k | beam disk | FEM disk | difference |")
    print("|---|---|---|---|")
    for k, b, w in zip(KS, target, omega, strict=True):
        print(f"| {k} | {b:.1f} | {w:.1f} | {100 * (w / b - 1):+.2f}% |")
    print("| k | omega_c (beam) | Omega_ct (beam casing, FEM disk) | paper | difference |")
    print("|---|---|---|---|---|")
    for k, ref in PAPER_CT.items():
        wc = casing_beam.frequency(k)
        ct = (wc + omega[KS == k][0]) / k
        print(f"| {k} | {wc:.2f} | {ct:.2f} | {ref} | {100 * (ct / ref - 1):+.2f}% |")


if __name__ == "__main__":
    main()
