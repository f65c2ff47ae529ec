"""The ``rom`` stage: the case's basis sampled at the contact interface, out/rom.npz.

``rom.basis`` picks the basis (rom.bases); ``model.type = "beam-full"`` is the full-order
reference: every mode of the beam model.
"""

from __future__ import annotations

from modalrub.schema import Case
from modalrub.stages import Stage, modes
from rom import build_interface, full_interface, read_modes, write_interface


def outputs(case: Case):
    return [case.out / "rom.npz"]


def interface(case: Case):
    """The case's modal interface, from its modes files."""
    disk, casing = (read_modes(p) for p in modes.outputs(case))
    if case.model.type == "beam-full":
        return full_interface(disk, casing)
    r = case.rom
    return build_interface(disk, casing, basis=r.built, max_frequency=r.max_frequency,
                           fixed_interface_frequency=r.fixed_interface_frequency)


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    face = interface(case)
    write_interface(outputs(case)[0], face)
    size = {"cutoff": case.rom.max_frequency, "family": case.rom.max_frequency,
            "craig-bampton": case.rom.fixed_interface_frequency}
    full = case.model.type == "beam-full"
    return {"basis": {"name": "full" if full else face.basis, "modes": face.n_modes,
                      "casing_modes": face.casing.n_modes, "disk_modes": face.disk.n_modes,
                      "max_frequency": None if full else size.get(face.basis),
                      "highest_frequency": face.omega_max}}


STAGE = Stage(name="rom", sections=("model", "rom"), packages=("rom",),
              inputs=modes.outputs, outputs=outputs, run=run)
