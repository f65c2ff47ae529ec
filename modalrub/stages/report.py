"""The ``report`` stage: plots, mode shapes and out/report/index.html."""

from __future__ import annotations

from modalrub.schema import Case
from modalrub.stages import Stage, StageNotImplemented, modes, simulate


def outputs(case: Case):
    return [case.out / "report" / "index.html"]


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    raise StageNotImplemented("the report stage is not implemented yet (issue 6)")


STAGE = Stage(name="report", sections=("outputs",), packages=("post",),
              inputs=lambda case: modes.outputs(case) + simulate.outputs(case),
              outputs=outputs, run=run)
