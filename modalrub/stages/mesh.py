"""The ``mesh`` stage: gmsh meshes of the bladed disk and the casing (2D model only).

Writes out/mesh/disk_sector.msh, disk.msh, casing_sector.msh and casing.msh: one periodic
sector of each structure and its full 360 deg mesh (the sector turned N times), see
``meshing.mesh``.
"""

from __future__ import annotations

from modalrub.errors import CaseError
from modalrub.schema import Case
from modalrub.stages import Stage, geometry
from rom import atomic_path


def outputs(case: Case):
    mesh = case.out / "mesh"
    return [mesh / "disk_sector.msh", mesh / "disk.msh", mesh / "casing_sector.msh",
            mesh / "casing.msh"]


def build(case: Case):
    """(disk sector, disk full, casing sector, casing full) meshes of a case."""
    from meshing.mesh import (  # needs gmsh
        GeometryError,
        casing_sector_mesh,
        disk_sector_mesh,
        full_mesh,
    )

    f = case.fem
    if not 2 * case.model.casing_max_k < f.casing_sectors:
        raise CaseError(case.path, "model.casing_max_k", "expected less than "
                        f"fem.casing_sectors / 2 = {f.casing_sectors / 2:g} (the cyclic "
                        f"casing solve needs 2 k < sectors), got {case.model.casing_max_k}")
    disk, casing = geometry(case)
    try:
        ds = disk_sector_mesh(disk, mesh_size=f.disk_mesh_size,
                              blade_mesh_size=f.blade_mesh_size, order=f.element_order,
                              corner_refinement=f.corner_refinement)
    except GeometryError as err:
        raise CaseError(case.path, f"disk.{err.key}", str(err)) from None
    cs = casing_sector_mesh(casing, n_sectors=f.casing_sectors, mesh_size=f.casing_mesh_size,
                            order=f.element_order)
    return ds, full_mesh(ds), cs, full_mesh(cs)


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    from meshing.mesh import write_msh

    meshes = build(case)
    for path, mesh in zip(outputs(case), meshes, strict=True):
        with atomic_path(path) as tmp:
            write_msh(tmp, mesh)
    ds, df, cs, cf = meshes
    return {"mesh": {
        "element_order": case.fem.element_order,
        "disk": {"sector_nodes": len(ds.points), "nodes": len(df.points),
                 "triangles": len(df.cells)},
        "casing": {"sector_nodes": len(cs.points), "nodes": len(cf.points),
                   "triangles": len(cf.cells)},
    }}


STAGE = Stage(name="mesh", sections=("model", "disk", "casing", "fem"),
              packages=("meshing",), inputs=lambda case: [], outputs=outputs, run=run)
