"""The 2D continuum model against the 1D beam model on the paper's geometry (docs/fem.md).

Computes both models' frequency tables by nodal diameter for cases/paper-n22-k4 (beam) and
cases/paper-n22-k4-fem (same geometry and materials, model = "fem"), writes
docs/fem-vs-beam.png and prints the markdown tables (frequencies, Omega_ct for k = 3, 4, 5).

    .venv/bin/python docs/scripts/fem_vs_beam.py
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from modalrub.schema import load_case  # noqa: E402
from modalrub.stages import _modes_beam, _modes_fem  # noqa: E402
from modalrub.stages import mesh as mesh_stage  # noqa: E402

PAPER_CT = {3: 301.56, 4: 343.58, 5: 390.37}  # Legrand et al. 2009 (docs/model.md 2)


def thin_ring(c, k):
    """docs/model.md 2: omega_k = sqrt(E I / (rho A R^4)) k (k^2 - 1) / sqrt(k^2 + 1)."""
    return math.sqrt(c.young * c.thickness**2 / 12 / (c.density * c.radius**4)) * k * (
        k * k - 1) / math.sqrt(k * k + 1)


def tables():
    beam_case = load_case(ROOT / "cases" / "paper-n22-k4")
    fem_case = load_case(ROOT / "cases" / "paper-n22-k4-fem")
    for sec in ("disk", "casing"):
        if getattr(beam_case, sec) != getattr(fem_case, sec):
            raise SystemExit(f"the two cases differ in [{sec}]: not the same geometry")
    bd, bc = _modes_beam.compute(beam_case)
    with tempfile.TemporaryDirectory() as tmp:
        case = fem_case.replace(path=Path(tmp) / "case.toml")
        mesh_stage.run(case)
        fd, fc = _modes_fem.compute(case)
    return fem_case, {"beam": (bd, bc), "fem": (fd, fc)}


def _fem_disk(case, **disk):
    case = case.replace(disk=dataclasses.replace(case.disk, **disk))
    with tempfile.TemporaryDirectory() as tmp:
        case = case.replace(path=Path(tmp) / "case.toml")
        mesh_stage.run(case)
        d, _ = _modes_fem.compute(case)
    return d.frequency(case.model.nodal_diameter)


def explain(case) -> str:
    """Where the disk difference comes from: blade shape, root flexibility, springs."""
    d, k = case.disk, case.model.nodal_diameter
    # Euler-Bernoulli clamped-free beam, first bending: (1.8751)^2 sqrt(E I / (rho A L^4))
    eb = 1.87510407**2 * math.sqrt(d.young * d.blade_thickness**2 / 12
                                   / (d.density * d.blade_length**4))
    straight = _fem_disk(case, curvature=0.0)
    curved = _fem_disk(case)
    beam_case = load_case(ROOT / "cases" / "paper-n22-k4")
    stiff = dataclasses.replace(beam_case.beam, root_tangential_stiffness=1e12,
                                root_rotational_stiffness=1e12, coupling_stiffness=0.0,
                                root_radial_stiffness=1e12)
    bd_stiff, _ = _modes_beam.compute(beam_case.replace(beam=stiff))
    bd_straight, _ = _modes_beam.compute(beam_case.replace(
        beam=stiff, disk=dataclasses.replace(beam_case.disk, curvature=0.0)))
    rows = [f"| disk, k = {k} | omega (rad/s) |", "|---|---|",
            f"| Euler-Bernoulli cantilever, L = {d.blade_length} m (closed form) | {eb:.1f} |",
            f"| beam model, straight blade, rigid root springs | "
            f"{bd_straight.frequency(k):.1f} |",
            f"| beam model, curved blade, rigid root springs | {bd_stiff.frequency(k):.1f} |",
            f"| FEM, straight blade (continuum root in the disk) | {straight:.1f} |",
            f"| FEM, curved blade (the case) | {curved:.1f} |"]
    return "\n".join(rows)


def main():
    case, res = tables()
    (bd, bc), (fd, fc) = res["beam"], res["fem"]
    ks_c = [int(k) for k in fc.ks]
    ks_d = [int(k) for k in fd.ks]
    lines = ["| k | casing beam | casing FEM | thin ring | FEM / ring - 1 | disk beam | disk FEM |",
             "|---|---|---|---|---|---|---|"]
    for k in range(1, max(ks_c + ks_d) + 1):
        def cell(m, k=k):
            return f"{m.frequency(k):.1f}" if k in m.ks else "-"
        ring = thin_ring(case.casing, k) if k >= 2 else None
        rel = f"{fc.frequency(k) / ring - 1:+.2%}" if ring and k in fc.ks else "-"
        lines.append(f"| {k} | {cell(bc)} | {cell(fc)} | "
                     f"{f'{ring:.1f}' if ring else '-'} | {rel} | {cell(bd)} | {cell(fd)} |")
    print("\n".join(lines))
    print()
    ct = ["| k | paper | beam | FEM |", "|---|---|---|---|"]
    out = {}
    for k, paper in PAPER_CT.items():
        b = (bc.frequency(k) + bd.frequency(k)) / k
        f = (fc.frequency(k) + fd.frequency(k)) / k
        out[k] = {"paper": paper, "beam": b, "fem": f}
        ct.append(f"| {k} | {paper:.2f} | {b:.2f} | {f:.2f} |")
    print("\n".join(ct))
    print(json.dumps(out, indent=1))

    print()
    print(explain(case))

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    ax = axes[0]
    kk = np.arange(2, max(ks_c) + 1)
    ax.semilogy(kk, [thin_ring(case.casing, k) for k in kk], "k-", lw=0.8,
                label="thin ring (docs/model.md 2)")
    ax.semilogy(bc.ks, bc.frequencies, "s", mfc="none", label="beam (40 curved elements)")
    ax.semilogy(fc.ks, fc.frequencies, "o", ms=4, label="FEM (P2 plane stress)")
    ax.set_title("casing")
    ax2 = axes[1]
    ax2.plot(bd.ks, bd.frequencies, "s-", mfc="none", label="beam (root springs, calibrated)")
    ax2.plot(fd.ks, fd.frequencies, "o-", ms=4, label="FEM (continuum disk, clamped hub)")
    ax2.set_title("bladed disk (lowest family)")
    for a in axes:
        a.set_xlabel("nodal diameter k")
        a.set_ylabel("omega (rad/s)")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("Paper geometry (N = 22): frequencies by nodal diameter, beam vs 2D FEM")
    fig.savefig(ROOT / "docs" / "fem-vs-beam.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
