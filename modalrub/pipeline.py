"""The pipeline of a case: its stages in order."""

from __future__ import annotations

from modalrub.schema import Case
from modalrub.stages import Stage

__all__ = ["ORDER", "stages_for"]

ORDER = ("mesh", "modes", "rom", "simulate", "study", "report")


def stages_for(case: Case) -> list[Stage]:
    """The stages of a case's pipeline, in order (``mesh`` only for the 2D model, ``study``
    only for a case with a study grid)."""
    from modalrub.stages import mesh, modes, report, rom, simulate, study

    chain = [modes.STAGE, rom.STAGE, simulate.STAGE, report.STAGE]
    if case.model.type == "fem":
        chain.insert(0, mesh.STAGE)
    if case.study.grid:
        chain.insert(-1, study.STAGE)
    return chain
