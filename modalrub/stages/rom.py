"""The ``rom`` stage: the oriented pairs sampled at the contact interface, out/rom.npz."""

from __future__ import annotations

from modalrub.schema import Case
from modalrub.stages import Stage, modes
from rom import read_modes, reduced_interface, write_interface


def outputs(case: Case):
    return [case.out / "rom.npz"]


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    disk_path, casing_path = modes.outputs(case)
    face = reduced_interface(read_modes(disk_path), read_modes(casing_path))
    write_interface(outputs(case)[0], face)
    # summary.json's keys are fixed by the issues: the modal interface adds none (its
    # provenance is in rom.npz's info)
    return {}


STAGE = Stage(name="rom", sections=("model",), packages=("rom",),
              inputs=modes.outputs, outputs=outputs, run=run)
