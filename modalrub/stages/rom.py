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
    return {"rom": {
        "model": face.model, "k": face.k, "n_blades": face.n_blades,
        "omega_casing": float(face.casing.omega[0]), "omega_disk": float(face.disk.omega[0]),
        "casing_radial_peak": float(face.info["casing.alpha"]),
        "disk_radial_peak": float(face.info["disk.alpha"]),
        "physical_correction_available": face.casing.flexibility is not None
        and face.disk.flexibility is not None}}


STAGE = Stage(name="rom", sections=("model",), packages=("rom",),
              inputs=modes.outputs, outputs=outputs, run=run)
