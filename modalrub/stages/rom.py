"""The ``rom`` stage: the oriented pairs sampled at the contact interface, out/rom.npz."""

from __future__ import annotations

from modalrub.schema import Case
from modalrub.stages import Stage, StageNotImplemented, modes


def outputs(case: Case):
    return [case.out / "rom.npz"]


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    raise StageNotImplemented("the rom stage (the modal interface) is not implemented yet "
                              "(issue 4)")


STAGE = Stage(name="rom", sections=("model", "contact"), packages=("rom",),
              inputs=modes.outputs, outputs=outputs, run=run)
