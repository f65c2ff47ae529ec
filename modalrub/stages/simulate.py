"""The ``simulate`` stage: the speed sweep with blade-tip contact, out/sim/."""

from __future__ import annotations

from modalrub.schema import Case
from modalrub.stages import Stage, StageNotImplemented, rom


def outputs(case: Case):
    return [case.out / "sim" / "sweep.npz"]


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    raise StageNotImplemented("the simulate stage (the contact integrator) is not "
                              "implemented yet (issue 4)")


STAGE = Stage(name="simulate", sections=("model", "contact", "excitation", "time", "study"),
              packages=("rom", "contact"), inputs=rom.outputs, outputs=outputs, run=run)
