"""The ``modes`` stage: frequencies by nodal diameter and the retained pair of each structure.

Writes out/modes/disk.npz and out/modes/casing.npz (``rom.StructureModes``).
"""

from __future__ import annotations

from modalrub.schema import Case
from modalrub.stages import Stage, StageNotImplemented


def outputs(case: Case):
    return [case.out / "modes" / "disk.npz", case.out / "modes" / "casing.npz"]


def inputs(case: Case):
    if case.model.type == "fem":
        from modalrub.stages import mesh
        return mesh.outputs(case)
    return []


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    raise StageNotImplemented(f"the modes stage for model = '{case.model.type}' is not "
                              "implemented yet (issues 3 and 5)")


STAGE = Stage(name="modes", sections=("model", "disk", "casing", "beam", "fem"),
              packages=("meshing", "beam", "fem", "rom"), inputs=inputs, outputs=outputs,
              run=run)
