"""The ``mesh`` stage: gmsh meshes of the bladed disk and the casing (2D model only)."""

from __future__ import annotations

from modalrub.schema import Case
from modalrub.stages import Stage, StageNotImplemented


def outputs(case: Case):
    mesh = case.out / "mesh"
    return [mesh / "disk_sector.msh", mesh / "disk.msh", mesh / "casing_sector.msh",
            mesh / "casing.msh"]


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    raise StageNotImplemented("the mesh stage (gmsh meshes for model = 'fem') is not "
                              "implemented yet (issue 5)")


STAGE = Stage(name="mesh", sections=("model", "disk", "casing", "fem"),
              packages=("meshing",), inputs=lambda case: [], outputs=outputs, run=run)
