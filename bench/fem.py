"""Benchmark of the 2D model: accuracy against cost of its meshes, sector against full annulus.

For each element order (P1, P2) and mesh scale s (element sizes = s x the case's fem.*
sizes, s = 1 its default mesh), measures for the disk and the casing of a case (default
``cases/paper-n22-k4-fem``, the twin; docs/fem-bench.json holds the solid-annulus variant's):
- the retained pair's frequency (k = model.nodal_diameter) and the whole frequency table,
  hence the critical speeds Omega_ct = (omega_c + omega_bd) / k for k = 3, 4, 5,
- the wall time of the sector route (assembly + one cyclic solve per k) and, where affordable,
  of the full annulus (assembly + one solve for all k), and their dof counts;
then the whole case at the default mesh (mesh, modes and ROM stages with the case's basis,
wall time and peak memory). Errors are taken against the finest P2 sector mesh. Prints JSON
(``--out`` also writes it to a file); docs/scripts/fem_charts.py draws the charts from it.

    .venv/bin/python bench/fem.py --json [--quick] [--out docs/data/fem-twin-bench.json]
    .venv/bin/python bench/fem.py --case cases/paper-n22-k4-fem-annulus --out docs/fem-bench.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fem import Material, cyclic_modes, full_annulus_modes  # noqa: E402
from meshing.mesh import casing_sector_mesh, disk_sector_mesh  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.stages import geometry as stages_geometry  # noqa: E402
from modalrub.stages import mesh as mesh_stage  # noqa: E402

CASE = ROOT / "cases" / "paper-n22-k4-fem"
CT_KS = (3, 4, 5)  # the paper's critical speeds (docs/model.md 2)


def _materials(case):
    d, c = case.disk, case.casing
    return (Material(d.young, d.poisson, d.density, d.width),
            Material(c.young, c.poisson, c.density, c.width))


def _sectors(case, scale: float, order: int):
    f = case.fem
    disk, casing = stages_geometry(case)
    t0 = time.perf_counter()
    ds = disk_sector_mesh(disk, mesh_size=f.disk_mesh_size * scale,
                          blade_mesh_size=f.blade_mesh_size * scale, order=order,
                          corner_refinement=f.corner_refinement)
    cs = casing_sector_mesh(casing, n_sectors=f.casing_sectors,
                            mesh_size=f.casing_mesh_size * scale, order=order)
    return ds, cs, time.perf_counter() - t0


def _measure(sector, material, ks, k, clamp, full: bool, repeats: int = 2) -> dict:
    """One mesh: frequencies and the best of ``repeats`` timings (the machine is shared)."""
    sector_t, full_t = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cyc = cyclic_modes(sector, material=material, ks=ks, k=k, clamp=clamp)
        sector_t.append((cyc.seconds["assemble"] + cyc.seconds["solve"],
                         time.perf_counter() - t0))
    i = int(np.flatnonzero(cyc.ks == k)[0])
    out = {"sector_dofs": cyc.info["sector_dofs"], "full_dofs": cyc.info["full_dofs"],
           "sector_seconds": min(t[0] for t in sector_t),
           "sector_wall": min(t[1] for t in sector_t), "omega": float(cyc.omega[i, 0]),
           "table": cyc.omega[:, 0].tolist()}
    if full:
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = full_annulus_modes(sector, material=material, ks=ks, k=k, clamp=clamp)
            full_t.append((res.seconds["assemble"] + res.seconds["solve"],
                           time.perf_counter() - t0))
        out["full_seconds"] = min(t[0] for t in full_t)
        out["full_wall"] = min(t[1] for t in full_t)
        out["full_omega"] = float(res.omega[i, 0])
        out["full_table"] = res.omega[:, 0].tolist()
    return out


def convergence(case, scales: dict, full_limit: int, reference_scale: float) -> dict:
    """Frequencies, dofs and times per (order, scale); errors against the finest P2 mesh."""
    disk_mat, casing_mat = _materials(case)
    k = case.model.nodal_diameter
    disk_ks = list(range(1, (case.disk.n_blades - 1) // 2 + 1))
    casing_ks = list(range(2, case.model.casing_max_k + 1))
    rows = []
    runs = [(2, reference_scale, True)] + [(o, s, False) for o in (1, 2) for s in scales[o]]
    for order, scale, is_ref in runs:
        ds, cs, mesh_t = _sectors(case, scale, order)
        row = {"order": order, "scale": scale, "reference": is_ref, "mesh_seconds": mesh_t}
        for name, sector, mat, ks, clamp in (("disk", ds, disk_mat, disk_ks, "hub"),
                                             ("casing", cs, casing_mat, casing_ks, None)):
            full = (not is_ref) and 2 * sector.n_sectors * len(sector.points) <= full_limit
            row[name] = _measure(sector, mat, ks, k, clamp, full, repeats=1 if is_ref else 2)
        rows.append(row)
        print(f"P{order} s={scale:g}: disk {row['disk']['omega']:.6f} "
              f"({row['disk']['sector_seconds']:.2f} s), casing {row['casing']['omega']:.6f}",
              file=sys.stderr)
    for row in rows:
        d = dict(zip(disk_ks, row["disk"]["table"], strict=True))
        c = dict(zip(casing_ks, row["casing"]["table"], strict=True))
        row["critical_speeds"] = {str(kk): (c[kk] + d[kk]) / kk for kk in CT_KS
                                  if kk in c and kk in d}
    ref = rows[0]
    for row in rows:
        row["critical_speed_error"] = max(
            abs(v / ref["critical_speeds"][kk] - 1) for kk, v in row["critical_speeds"].items())
        for name in ("disk", "casing"):
            r = row[name]
            r["error"] = abs(r["omega"] / ref[name]["omega"] - 1)
            r["table_error"] = float(np.max(np.abs(np.array(r["table"])
                                                   / np.array(ref[name]["table"]) - 1)))
            if "full_omega" in r:
                r["sector_vs_full"] = float(np.max(np.abs(np.array(r["full_table"])
                                                          / np.array(r["table"]) - 1)))
    return {"k": k, "disk_ks": disk_ks, "casing_ks": casing_ks, "rows": rows}


def whole_case(case) -> dict:
    """Mesh, modes and ROM stages of the case at its own mesh, in a scratch directory (the
    ROM with the case's basis, written as the rom stage writes it)."""
    from modalrub.stages import modes as modes_stage
    from modalrub.stages import rom as rom_stage
    from rom import read_modes

    with tempfile.TemporaryDirectory() as tmp:
        c = case.replace(path=Path(tmp) / "case.toml")
        t0 = time.perf_counter()
        mesh_stage.run(c)
        t1 = time.perf_counter()
        summary = modes_stage.run(c)
        t2 = time.perf_counter()
        rom = rom_stage.run(c)["basis"]
        t3 = time.perf_counter()
        disk, casing = (read_modes(p) for p in modes_stage.outputs(c))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # MiB (Linux: KiB)
    return {"mesh_seconds": t1 - t0, "modes_seconds": t2 - t1, "rom_seconds": t3 - t2,
            "total_seconds": t3 - t0, "peak_rss_mib": peak,
            "omega_c": summary["omega_c"], "omega_bd": summary["omega_bd"],
            "critical_speed_analytic": summary["critical_speed_analytic"], "basis": rom,
            "disk_info": dict(disk.info), "casing_info": dict(casing.info)}


def sector_vs_full(case) -> dict:
    """Disk at the case's own mesh: sector route against full annulus (every k)."""
    disk_mat, _ = _materials(case)
    ds, _, _ = _sectors(case, 1.0, case.fem.element_order)
    ks = list(range(1, (case.disk.n_blades - 1) // 2 + 1))
    # best of five (the first run also loads the compiled forms; the machine is shared)
    r = _measure(ds, disk_mat, ks, case.model.nodal_diameter, "hub", True, repeats=5)
    r["speedup"] = r["full_seconds"] / r["sector_seconds"]
    return r


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print the results as JSON (default)")
    p.add_argument("--quick", action="store_true", help="coarse meshes only (a smoke run)")
    p.add_argument("--out", type=Path, help="also write the JSON to this file")
    p.add_argument("--case", type=Path, default=CASE)
    args = p.parse_args(argv)
    case = load_case(args.case)
    if args.quick:
        scales = {1: [1.0, 0.5], 2: [2.0, 1.0]}
        ref_scale, full_limit = 0.5, 30_000
    elif case.disk.shank_thickness > 0:  # the linked disk: ~4 times the annulus's nodes
        scales = {1: [1.0, 0.7, 0.5, 0.35], 2: [2.0, 1.5, 1.0, 0.7, 0.5]}
        ref_scale, full_limit = 0.35, 400_000
    else:
        scales = {1: [1.0, 0.5, 0.35, 0.25, 0.175, 0.125],
                  2: [2.0, 1.5, 1.0, 0.7, 0.5, 0.35, 0.25]}
        ref_scale, full_limit = 0.175, 200_000
    # the whole case first: the peak memory is the process's so far
    whole = whole_case(case)
    result = {"case": str(args.case.relative_to(ROOT)) if args.case.is_relative_to(ROOT)
              else str(args.case),
              "fem": dataclasses.asdict(case.fem), "whole_case": whole,
              "sector_vs_full": sector_vs_full(case),
              "convergence": convergence(case, scales, full_limit, ref_scale)}
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
