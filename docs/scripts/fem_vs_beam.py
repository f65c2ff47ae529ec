"""The 2D continuum twin against the 1D beam model on the paper's geometry (docs/fem.md).

Computes, live, the beam model of cases/paper-n22-k4, its 2D continuum twin
cases/paper-n22-k4-fem (the same blades on the linked disk fitted by
docs/scripts/calibrate_fem.py) and the stiff solid-annulus variant
cases/paper-n22-k4-fem-annulus, and prints markdown tables:

(a) frequencies by nodal diameter k = 1 .. 10, casing (beam, FEM, thin-ring formula) and
    disk (beam, twin, difference, annulus);
(b) the casing's critical speeds Omega_ct = (omega_c + omega_bd) / k for k = 3, 4, 5 against
    the paper's (Legrand et al. 2009, docs/model.md 2), each model with its own casing;
(c) the blade-tip pattern of the retained pair oriented by rom.build.orient_pair (mode 1 ~
    cos(k theta) radially): radial and tangential peaks, their ratio, and the MAC between the
    beam's and the twin's tip vectors [radial at the N tips; tangential at the N tips], for
    the case's k = 4 and for k = 3 and 5 (the cases with model.nodal_diameter replaced);
(d) for the annulus variant only: where its stiff disk family comes from (blade shape, root).

Writes docs/fem-vs-beam.png (frequency against nodal diameter, both structures, the three
disks) and, with --json PATH, the numbers as JSON (docs/data/fem-vs-beam.json).

    .venv/bin/python docs/scripts/fem_vs_beam.py --json docs/data/fem-vs-beam.json  # ~30 s
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fem import Material, cyclic_modes  # noqa: E402
from meshing.mesh import disk_sector_mesh  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.schema import LINKED_KEYS  # noqa: E402
from modalrub.stages import _modes_beam, _modes_fem, geometry  # noqa: E402
from modalrub.stages import mesh as mesh_stage  # noqa: E402
from rom.build import orient_pair  # noqa: E402

PAPER_CT = {3: 301.56, 4: 343.58, 5: 390.37}  # Legrand et al. 2009 (docs/model.md 2)
KS = range(1, 11)
RATIO_TOL = 0.10  # the tip pattern's radial / tangential ratio, twin against beam
# [disk] keys of the 2D model only: the beam model ignores them
FEM_ONLY = {"hub_radius", "poisson", *LINKED_KEYS}


def thin_ring(c, k):
    """docs/model.md 2: omega_k = sqrt(E I / (rho A R^4)) k (k^2 - 1) / sqrt(k^2 + 1)."""
    return math.sqrt(c.young * c.thickness**2 / 12 / (c.density * c.radius**4)) * k * (
        k * k - 1) / math.sqrt(k * k + 1)


def with_k(case, k):
    return case.replace(model=dataclasses.replace(case.model, nodal_diameter=k))


def fem_modes(case):
    """(disk, casing) StructureModes of a 2D case, meshed in a scratch directory."""
    with tempfile.TemporaryDirectory() as tmp:
        case = case.replace(path=Path(tmp) / "case.toml")
        mesh_stage.run(case)
        return _modes_fem.compute(case)


def load_cases():
    beam = load_case(ROOT / "cases" / "paper-n22-k4")
    twin = load_case(ROOT / "cases" / "paper-n22-k4-fem")
    annulus = load_case(ROOT / "cases" / "paper-n22-k4-fem-annulus")
    for name, other in (("twin", twin), ("annulus", annulus)):
        if beam.casing != dataclasses.replace(other.casing, poisson=beam.casing.poisson):
            raise SystemExit(f"the beam case and the {name} differ in [casing]")
        shared = {f.name for f in dataclasses.fields(beam.disk)} - FEM_ONLY
        diff = [key for key in sorted(shared)
                if getattr(beam.disk, key) != getattr(other.disk, key)]
        if diff:
            raise SystemExit(f"the beam case and the {name} differ in [disk] {diff}: "
                             "not the same blades")
    return beam, twin, annulus


def tip_pattern(modes):
    """Oriented pair at the tips: (radial (N, 2), tangential (N, 2), orient_pair's check)."""
    pair, check = orient_pair(modes)
    return modes.radial_op @ pair, modes.tangential_op @ pair, check


def mac(a, b):
    return float((a @ b) ** 2 / ((a @ a) * (b @ b)))


def compare_patterns(beam_modes, twin_modes):
    """Tip-pattern figures of the two disks' retained pairs (same k)."""
    out = {"k": int(beam_modes.k)}
    vec = {}
    for name, m in (("beam", beam_modes), ("twin", twin_modes)):
        r, t, check = tip_pattern(m)
        rp, tp = float(np.abs(r[:, 0]).max()), float(np.abs(t[:, 0]).max())
        # sign of the tangential pattern relative to the radial one (both ~ cos(k theta))
        phase = float(np.sign(r[:, 0] @ t[:, 0]))
        out[name] = {"radial_peak": rp, "tangential_peak": tp, "ratio": rp / tp,
                     "tangential_sign": phase, "oriented_by": check["oriented_by"],
                     "fit_residual": check["fit_residual"]}
        vec[name] = [np.concatenate([r[:, i], t[:, i]]) for i in range(2)]
    out["ratio_difference"] = out["twin"]["ratio"] / out["beam"]["ratio"] - 1
    # MAC[i][j]: beam mode i+1 against twin mode j+1 (diagonal ~1, off-diagonal ~0)
    out["mac"] = [[mac(vec["beam"][i], vec["twin"][j]) for j in range(2)] for i in range(2)]
    return out


def _disk_frequency(case, k, **disk):
    """Lowest disk frequency at nodal diameter k with [disk] values replaced (sector only)."""
    case = case.replace(disk=dataclasses.replace(case.disk, **disk))
    d, f = case.disk, case.fem
    geo, _ = geometry(case)
    sector = disk_sector_mesh(geo, mesh_size=f.disk_mesh_size,
                              blade_mesh_size=f.blade_mesh_size, order=f.element_order,
                              corner_refinement=f.corner_refinement)
    mat = Material(young=d.young, poisson=d.poisson, density=d.density, width=d.width)
    return float(cyclic_modes(sector, material=mat, ks=[k], k=k, clamp="hub").omega[0, 0])


def explain_annulus(beam_case, annulus_case) -> str:
    """Why the solid annulus's disk family is stiff: blade shape and root flexibility."""
    d, k = annulus_case.disk, annulus_case.model.nodal_diameter
    # Euler-Bernoulli clamped-free beam, first bending: (1.8751)^2 sqrt(E I / (rho A L^4))
    eb = 1.87510407**2 * math.sqrt(d.young * d.blade_thickness**2 / 12
                                   / (d.density * d.blade_length**4))
    straight = _disk_frequency(annulus_case, k, curvature=0.0)
    curved = _disk_frequency(annulus_case, k)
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
            f"| FEM annulus, straight blade (continuum root in the disk) | {straight:.1f} |",
            f"| FEM annulus, curved blade (cases/paper-n22-k4-fem-annulus) | {curved:.1f} |"]
    return "\n".join(rows)


def frequency_table(res, casing):
    (bd, bc), (td, tc), (ad, _) = res["beam"], res["twin"], res["annulus"]

    def f(m, k):
        return m.frequency(k) if k in m.ks else None

    def cell(v, fmt="{:.1f}"):
        return "-" if v is None else fmt.format(v)

    lines = ["| k | casing beam | casing FEM | thin ring | disk beam | disk twin | twin / beam - 1"
             " | disk annulus |", "|---|---|---|---|---|---|---|---|"]
    rows = []
    for k in KS:
        ring = thin_ring(casing, k) if k >= 2 else None
        row = {"k": k, "casing_beam": f(bc, k), "casing_fem": f(tc, k), "thin_ring": ring,
               "disk_beam": f(bd, k), "disk_twin": f(td, k), "disk_annulus": f(ad, k)}
        row["twin_difference"] = (row["disk_twin"] / row["disk_beam"] - 1
                                  if row["disk_twin"] and row["disk_beam"] else None)
        rows.append(row)
        lines.append(f"| {k} | {cell(row['casing_beam'])} | {cell(row['casing_fem'])} | "
                     f"{cell(ring)} | {cell(row['disk_beam'])} | {cell(row['disk_twin'])} | "
                     f"{cell(row['twin_difference'], '{:+.2%}')} | "
                     f"{cell(row['disk_annulus'])} |")
    return "\n".join(lines), rows


def critical_speed_table(res):
    (bd, bc), (td, tc), (ad, ac) = res["beam"], res["twin"], res["annulus"]
    lines = ["| k | paper | beam | beam - paper | twin | twin - paper | annulus |",
             "|---|---|---|---|---|---|---|"]
    out = {}
    for k, paper in PAPER_CT.items():
        b = (bc.frequency(k) + bd.frequency(k)) / k
        t = (tc.frequency(k) + td.frequency(k)) / k
        a = (ac.frequency(k) + ad.frequency(k)) / k
        out[k] = {"paper": paper, "beam": b, "twin": t, "annulus": a,
                  "beam_difference": b / paper - 1, "twin_difference": t / paper - 1}
        lines.append(f"| {k} | {paper:.2f} | {b:.2f} | {b / paper - 1:+.3%} | {t:.2f} | "
                     f"{t / paper - 1:+.3%} | {a:.2f} |")
    return "\n".join(lines), out


def pattern_table(patterns):
    lines = ["| k | model | radial peak | tangential peak | radial / tangential | "
             "twin / beam - 1 | MAC mode 1 | MAC mode 2 | MAC cross (max) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for p in patterns:
        for name in ("beam", "twin"):
            q = p[name]
            tail = "| | | | |"
            if name == "twin":
                m = p["mac"]
                tail = (f"| {p['ratio_difference']:+.1%} | {m[0][0]:.4f} | {m[1][1]:.4f} | "
                        f"{max(m[0][1], m[1][0]):.1e} |")
            lines.append(f"| {p['k']} | {name} | {q['radial_peak']:.4g} | "
                         f"{q['tangential_peak']:.4g} | {q['ratio']:.4f} {tail}")
    return "\n".join(lines)


def root_table(beam_case, res, patterns):
    """Radial / tangential tip ratio of the blade on a rigid root, beam and FEM, and as fitted.

    The beam model with rigid root springs and the FEM solid annulus both hold the blade root
    (nearly) still: the same curved blade should give the same ratio there. The fitted disks
    then differ by how their root compliance splits between tangential translation (which
    lowers the ratio) and rotation.
    """
    k0 = int(res["twin"][0].k)
    stiff = dataclasses.replace(beam_case.beam, root_tangential_stiffness=1e12,
                                root_rotational_stiffness=1e12, coupling_stiffness=0.0,
                                root_radial_stiffness=1e12)
    rigid = _modes_beam.compute(beam_case.replace(beam=stiff))[0]
    ratio = lambda m: float(np.abs(tip_pattern(m)[0][:, 0]).max()  # noqa: E731
                            / np.abs(tip_pattern(m)[1][:, 0]).max())
    fitted = next(p for p in patterns if p["k"] == k0)
    rows = [("beam model, rigid root springs (clamped blade)", ratio(rigid)),
            ("FEM solid annulus (blade root in a stiff disk)", ratio(res["annulus"][0])),
            ("beam model, calibrated root springs (paper-n22-k4)", fitted["beam"]["ratio"]),
            ("FEM twin, linked disk (paper-n22-k4-fem)", fitted["twin"]["ratio"])]
    lines = [f"| disk, k = {k0} | radial / tangential at the tips |", "|---|---|"]
    lines += [f"| {name} | {v:.4f} |" for name, v in rows]
    return "\n".join(lines), {name: v for name, v in rows}


def diagram(res, path):
    (bd, bc), (td, tc), (ad, _) = res["beam"], res["twin"], res["annulus"]
    fig, ax = plt.subplots(figsize=(8.2, 5.4), constrained_layout=True)
    disk_color, casing_color = "tab:blue", "tab:red"
    ks = lambda m: [k for k in m.ks if 1 <= k <= max(KS)]  # noqa: E731
    fr = lambda m: [m.frequency(k) for k in ks(m)]  # noqa: E731
    ax.semilogy(ks(ad), fr(ad), "^:", color="tab:gray", mfc="none", ms=7,
                label="disk, FEM solid annulus (paper-n22-k4-fem-annulus)")
    ax.semilogy(ks(bd), fr(bd), "s-", color=disk_color, mfc="none", ms=9, lw=1.5,
                label="disk, beam model (paper-n22-k4)")
    ax.semilogy(ks(td), fr(td), "o--", color="tab:cyan", ms=4.5, lw=1.0,
                label="disk, FEM twin: linked disk (paper-n22-k4-fem)")
    ax.semilogy(ks(bc), fr(bc), "s-", color=casing_color, mfc="none", ms=9, lw=1.5,
                label="casing, beam model (40 curved elements)")
    ax.semilogy(ks(tc), fr(tc), "o--", color="tab:orange", ms=4.5, lw=1.0,
                label="casing, FEM (P2 plane stress)")
    k0 = int(td.k)
    ax.axvline(k0, color="k", lw=0.6, alpha=0.4)
    ax.annotate(f"retained pair k = {k0}", (k0, 150), xytext=(4, 0),
                textcoords="offset points", fontsize=8, alpha=0.7)
    ax.set_xticks(list(KS))
    ax.set_xlim(0.5, max(KS) + 0.5)
    ax.set_ylim(140, 8000)
    ticks = [200, 300, 500, 700, 1000, 2000, 3000, 5000]
    ax.yaxis.set_major_locator(matplotlib.ticker.FixedLocator(ticks))
    ax.yaxis.set_major_formatter(matplotlib.ticker.FixedFormatter([str(t) for t in ticks]))
    ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("nodal diameter k")
    ax.set_ylabel("lowest frequency of the k-nodal-diameter pair, omega (rad/s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8.5, loc="upper left")
    ax.set_title("Paper geometry (N = 22): beam model vs its 2D FEM twin, by nodal diameter",
                 fontsize=10.5)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, help="write the numbers to this JSON file")
    parser.add_argument("--png", type=Path, default=ROOT / "docs" / "fem-vs-beam.png")
    args = parser.parse_args(argv)

    beam_case, twin_case, annulus_case = load_cases()
    k0 = twin_case.model.nodal_diameter
    res = {"beam": _modes_beam.compute(beam_case), "twin": fem_modes(twin_case),
           "annulus": fem_modes(annulus_case)}

    freq, rows = frequency_table(res, twin_case.casing)
    ct, cts = critical_speed_table(res)
    patterns = []
    for k in sorted(PAPER_CT):
        if k == k0:
            b, t = res["beam"][0], res["twin"][0]
        else:
            b = _modes_beam.compute(with_k(beam_case, k))[0]
            t = fem_modes(with_k(twin_case, k))[0]
        patterns.append(compare_patterns(b, t))

    print("## Frequencies by nodal diameter (rad/s)\n")
    print(freq)
    print("\n## Critical speeds Omega_ct = (omega_c + omega_bd) / k (rad/s), each model with "
          "its own casing\n")
    print(ct)
    print(f"\n## Blade-tip pattern of the oriented pair (mode 1 ~ cos(k theta) radially; "
          f"peaks of mode 1, m kg^-1/2; retained pair: k = {k0})\n")
    print(pattern_table(patterns))
    bad = [p["k"] for p in patterns if abs(p["ratio_difference"]) > RATIO_TOL]
    if bad:
        print(f"\nNOTE: the twin's radial / tangential tip ratio differs from the beam's by more "
              f"than {RATIO_TOL:.0%} for k = {bad}.")
    print("\n## Where the ratio comes from: the blade alone (rigid root) against the root's "
          f"compliance, k = {k0}\n")
    root, root_data = root_table(beam_case, res, patterns)
    print(root)
    print("\n## The solid-annulus variant: where its stiff disk family comes from\n")
    print(explain_annulus(beam_case, annulus_case))

    diagram(res, args.png)
    if args.json:
        data = {"source": "docs/scripts/fem_vs_beam.py",
                "cases": {"beam": "cases/paper-n22-k4", "twin": "cases/paper-n22-k4-fem",
                          "annulus": "cases/paper-n22-k4-fem-annulus"},
                "units": "rad/s; tip peaks in m kg^-1/2 (mass-normalised modes)",
                "frequencies": rows, "critical_speeds": {str(k): v for k, v in cts.items()},
                "tip_patterns": patterns, "tip_ratio_root": root_data, "retained_k": k0}
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()
