"""The pipeline's stages: what each reads, what it writes, and the library call that does it.

A stage is a module with a :class:`Stage` description and a ``run(case, *, jobs, progress)``
function that reads the previous stage's files under ``case.out``, writes its own outputs
atomically (``rom.atomic_path``) and returns its fragment of ``out/summary.json``.
The driver (``modalrub.driver``) decides when a stage is up to date from the case sections it
reads, the files it reads and the source of the packages it uses.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from meshing.geometry import BladedDisk, Casing
from modalrub.schema import LINKED_KEYS, Case

__all__ = ["Stage", "StageNotImplemented", "geometry", "stages_for"]


class StageNotImplemented(RuntimeError):
    """Raised by a stage that cannot run for this case yet; nothing is written."""


@dataclass(frozen=True)
class Stage:
    """One step of the pipeline.

    name : the stage's name on the command line.
    sections : the case sections it reads (a change reruns it).
    packages : the top-level packages whose source it runs (a change reruns it).
    inputs : case -> the files it reads (outputs of earlier stages).
    outputs : case -> the files it writes (all of them; ``out/summary.json`` is the driver's).
    run : case, jobs, progress -> summary fragment (a JSON-able dict).
    distributed : its runs can go to a Dask scheduler: ``run`` also takes ``scheduler``
        (an address, or None), which the driver passes from ``modalrub run --scheduler``.
    """

    name: str
    sections: tuple[str, ...]
    packages: tuple[str, ...]
    inputs: Callable[[Case], list[Path]]
    outputs: Callable[[Case], list[Path]]
    run: Callable[..., dict]
    distributed: bool = False


def geometry(case: Case) -> tuple[BladedDisk, Casing]:
    """The case's (disk, casing) geometry, shared by the beam model and the meshes."""
    d, c = case.disk, case.casing
    disk = BladedDisk(n_blades=d.n_blades, tip_radius=d.tip_radius,
                      blade_length=d.blade_length, blade_thickness=d.blade_thickness,
                      width=d.width, curvature=d.curvature, lean=d.lean,
                      hub_radius=d.hub_radius,
                      **{name: getattr(d, name) for name in LINKED_KEYS})
    return disk, Casing(radius=c.radius, thickness=c.thickness, width=c.width)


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
