"""Calibrate the linked disk of the 2D model to the calibrated beam model (docs/fem.md).

The beam model's disk is a spring network fitted to the paper's critical speeds
(docs/calibration.md): root tangential and rotational springs and root-to-root coupling
springs. The 2D twin keeps every [disk] value the beam case has (Table 1, the blade length,
lean and curvature: the same blade line) and builds the springs out of steel: two shanks per
blade (tangential and rotational compliance), U-shaped links between neighbouring platforms
(the coupling). Seven numbers are chosen, the shank thickness and spacing, the platform's
thickness and width, the link thickness, the links' clearance above the hub circle (which
sets link_radius) and the hub radius, by least squares in log space on the relative
differences of
- the lowest disk frequency by nodal diameter, k = 2 .. 10, against the beam model's (k = 3,
  4, 5, the paper's critical speeds, weighted three times, k = 2 and 10, the ends, twice);
- the radial / tangential ratio of the blade-tip pattern of the retained k = 4 pair (the
  curvature coupling that drives the interaction; weighted three times).
The search starts from the case's own values; the result is rounded (0.01 mm; 0.1 mm for
the radii and the platform) and checked again, with Omega_ct = (omega_c + omega_bd) / k.

    .venv/bin/python docs/scripts/calibrate_fem.py            # a few minutes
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
from meshing.mesh import disk_sector_mesh, full_mesh  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.stages import _modes_beam, geometry  # noqa: E402

KS = np.arange(2, 11)
WEIGHT = np.where(np.isin(KS, (3, 4, 5)), 3.0, np.where(np.isin(KS, (2, 10)), 2.0, 1.0))
PAPER_CT = {3: 301.56, 4: 343.58, 5: 390.37}  # Legrand et al. 2009 (docs/model.md 2)
# the search variables: six linked-disk keys and the links' clearance above the hub circle
NAMES = ("shank_thickness", "shank_spacing", "link_thickness", "link_clearance", "hub_radius",
         "platform_thickness", "platform_width")
ROUND = (1e-5, 1e-5, 1e-5, 1e-4, 1e-4, 1e-4, 1e-4)  # m
LOW = (5e-4, 2e-3, 3e-4, 5e-4, 0.05, 4e-3, 0.03)  # m, the search box
HIGH = (9e-3, 3.5e-2, 6e-3, 0.1, 0.24, 0.03, 0.07)


def disk_keys(x) -> dict:
    """[disk] values of the search variables ``x`` (NAMES)."""
    v = dict(zip(NAMES, (float(e) for e in x), strict=True))
    clearance = v.pop("link_clearance")
    v["link_radius"] = v["hub_radius"] + clearance + v["link_thickness"] / 2
    return v


def search_variables(disk) -> np.ndarray:
    """NAMES of a [disk] section."""
    clearance = disk.link_radius - disk.link_thickness / 2 - disk.hub_radius
    return np.array([clearance if n == "link_clearance" else getattr(disk, n) for n in NAMES])


def tip_ratio(pair, radial, tangential) -> float:
    """Radial / tangential amplitude of a pair's blade-tip pattern (both members: the
    pattern's peak ratio for a pure k-harmonic)."""
    r, t = radial @ pair, tangential @ pair
    return float(np.sqrt((r**2).sum() / (t**2).sum()))


def fem_disk(case, **disk):
    """(lowest disk frequency for k in KS, tip ratio of the retained pair) of ``case`` with
    its [disk] values replaced."""
    from modalrub.stages._modes_fem import interface_operators

    case = case.replace(disk=dataclasses.replace(case.disk, **disk))
    d, f = case.disk, case.fem
    geo, _ = geometry(case)
    sector = disk_sector_mesh(geo, mesh_size=f.disk_mesh_size, blade_mesh_size=f.blade_mesh_size,
                              order=f.element_order, corner_refinement=f.corner_refinement)
    mat = Material(young=d.young, poisson=d.poisson, density=d.density, width=d.width)
    res = cyclic_modes(sector, material=mat, ks=KS, k=case.model.nodal_diameter, clamp="hub")
    full = full_mesh(sector)
    theta = 2 * np.pi * np.arange(d.n_blades) / d.n_blades
    ops = interface_operators(full.groups["tips"], theta, 2 * len(full.points))
    return res.omega[:, 0], tip_ratio(res.pair, *ops)


def main():
    fem_case = load_case(ROOT / "cases" / "paper-n22-k4-fem")
    beam_case = load_case(ROOT / "cases" / "paper-n22-k4")
    disk_beam, casing_beam = _modes_beam.compute(beam_case)
    target = np.array([disk_beam.frequency(int(k)) for k in KS])
    target_ratio = tip_ratio(disk_beam.pair, disk_beam.radial_op, disk_beam.tangential_op)
    start = search_variables(fem_case.disk)
    t0 = time.perf_counter()

    def residual(logx):
        try:
            w, ratio = fem_disk(fem_case, **disk_keys(np.exp(logx)))
        except ValueError:  # parts that do not fit (meshing.mesh refuses the geometry)
            return np.full(KS.size + 1, 3.0)
        return np.append(WEIGHT * (w / target - 1), 3.0 * (ratio / target_ratio - 1))

    fit = least_squares(residual, np.log(start), diff_step=0.02, max_nfev=80,
                        bounds=(np.log(LOW), np.log(HIGH)))
    found = np.exp(fit.x)
    rounded = np.round(found / ROUND) * ROUND
    final = {k: round(v, 5) for k, v in disk_keys(rounded).items()}
    omega, ratio = fem_disk(fem_case, **final)
    print(f"fit: {fit.nfev} evaluations, {time.perf_counter() - t0:.0f} s; from "
          + ", ".join(f"{k} = {v:.5g}" for k, v in zip(NAMES, start, strict=True)))
    print("found:   " + ", ".join(f"{k} = {v:.6g}" for k, v in disk_keys(found).items()))
    print("rounded: " + ", ".join(f"{k} = {v:.5g}" for k, v in final.items()))
    print("| k | beam disk | FEM disk | difference |")
    print("|---|---|---|---|")
    for k, b, w in zip(KS, target, omega, strict=True):
        print(f"| {k} | {b:.1f} | {w:.1f} | {100 * (w / b - 1):+.2f}% |")
    print(f"tip ratio radial / tangential of the k = {fem_case.model.nodal_diameter} pair: beam "
          f"{target_ratio:.4f}, FEM {ratio:.4f} ({100 * (ratio / target_ratio - 1):+.1f}%)")
    print("| k | omega_c (beam) | Omega_ct (beam casing, FEM disk) | paper | difference |")
    print("|---|---|---|---|---|")
    for k, ref in PAPER_CT.items():
        wc = casing_beam.frequency(k)
        ct = (wc + omega[KS == k][0]) / k
        print(f"| {k} | {wc:.2f} | {ct:.2f} | {ref} | {100 * (ct / ref - 1):+.2f}% |")


if __name__ == "__main__":
    main()
