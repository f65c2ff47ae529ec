"""The pipeline's stages: what each reads, what it writes, and the library call that does it.

A stage is a module with a :class:`Stage` description and a ``run(case, *, jobs, progress)``
function that reads the previous stage's files under ``case.out``, writes its own outputs
atomically (``rom.atomic_path``) and returns its fragment of ``out/summary.json``.
The driver (``modalrub.driver``) decides when a stage is up to date from the case sections it
reads, the files it reads and the source of the packages it uses (:meth:`Stage.code_digest`);
``modalrub.pipeline`` chains the stages of a case.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from meshing.geometry import BladedDisk, Casing
from modalrub.schema import LINKED_KEYS, Case
from rom.files import content_digest

__all__ = ["Stage", "StageNotImplemented", "geometry"]

_ROOT = Path(__file__).resolve().parents[2]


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

    def code_digest(self) -> str:
        """Digest of the source the stage runs: the schema, this module, the stage's own
        modules (``modalrub/stages/*NAME*.py``) and its packages, each file with its path."""
        stages = _ROOT / "modalrub" / "stages"
        files = [_ROOT / "modalrub" / "schema.py", stages / "__init__.py"]
        files += sorted(stages.glob(f"*{self.name}*.py"))
        for pkg in self.packages:
            files += sorted((_ROOT / pkg).rglob("*.py"))
        return content_digest(*(chunk for f in files
                                for chunk in (str(f.relative_to(_ROOT)).encode(), f.read_bytes())))


def geometry(case: Case) -> tuple[BladedDisk, Casing]:
    """The case's (disk, casing) geometry, shared by the beam model and the meshes."""
    d, c = case.disk, case.casing
    disk = BladedDisk(n_blades=d.n_blades, tip_radius=d.tip_radius,
                      blade_length=d.blade_length, blade_thickness=d.blade_thickness,
                      width=d.width, curvature=d.curvature, lean=d.lean,
                      hub_radius=d.hub_radius,
                      **{name: getattr(d, name) for name in LINKED_KEYS})
    return disk, Casing(radius=c.radius, thickness=c.thickness, width=c.width)
