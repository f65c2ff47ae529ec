"""The ``modes`` stage: frequencies by nodal diameter and the retained pair of each structure.

Writes out/modes/disk.npz and out/modes/casing.npz (``rom.StructureModes``); the model's own
code lives in ``_modes_beam`` (the 1D beam model, for "beam" and "beam-full") and
``_modes_fem`` (the 2D continuum).
"""

from __future__ import annotations

import importlib

import numpy as np

from modalrub.errors import CaseError
from modalrub.schema import Case
from modalrub.stages import Stage, StageNotImplemented
from rom import critical_speed, write_modes

_BACKENDS = {"beam": "_modes_beam", "beam-full": "_modes_beam", "fem": "_modes_fem"}


def outputs(case: Case):
    return [case.out / "modes" / "disk.npz", case.out / "modes" / "casing.npz"]


def inputs(case: Case):
    if case.model.type == "fem":
        from modalrub.stages import mesh
        return mesh.outputs(case)
    return []


def _table(modes) -> dict[str, float]:
    """Frequency table keyed by nodal diameter as a string (the summary.json format)."""
    return {str(int(k)): float(w) for k, w in zip(modes.ks, modes.frequencies, strict=True)}


# a retained pair below this fraction of the other structure's is a mechanism, not a mode: a
# part held by nothing (numerically zero eigenvalues come out as 0 or as 1e-2 rad/s)
MECHANISM = 1e-3


def _check_pairs(case: Case, disk, casing) -> None:
    """Refuse a retained pair of zero frequency (a structure with a mechanism at k): nothing
    downstream means anything with it (a critical speed of the casing's alone, a basis that
    cannot be normalised)."""
    k = case.model.nodal_diameter
    for this, other, where in ((disk, casing, "disk"), (casing, disk, "casing")):
        low, ref = float(np.min(this.omega)), float(np.min(other.omega))
        if not (np.isfinite(low) and low > MECHANISM * ref):
            beside = "casing" if where == "disk" else "disk"
            held = ("its blades are held by nothing stiff: beam.root_* springs, the 2D disk's "
                    "shanks, platforms and links" if where == "disk" else
                    "the ring is held by nothing stiff")
            raise CaseError(case.path, where, f"the k = {k} pair's frequency is {low:.3g} "
                            f"rad/s, a mechanism beside the {beside}'s {ref:.4g} rad/s "
                            f"({held}); expected a pair of positive stiffness, above "
                            f"{MECHANISM:g} times the other structure's")


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    name = _BACKENDS[case.model.type]
    try:
        backend = importlib.import_module(f"modalrub.stages.{name}")
    except ModuleNotFoundError as err:
        if err.name != f"modalrub.stages.{name}":
            raise
        raise StageNotImplemented(f"the modes stage for model = '{case.model.type}' is not "
                                  "available in this installation") from None
    disk, casing = backend.compute(case, progress=progress)
    _check_pairs(case, disk, casing)
    disk_path, casing_path = outputs(case)
    write_modes(disk_path, disk)
    write_modes(casing_path, casing)
    k = case.model.nodal_diameter
    omega_c, omega_bd = casing.frequency(k), disk.frequency(k)
    out = {
        "model": case.model.type,
        "frequencies": {"casing": _table(casing), "disk": _table(disk)},
        "nodal_diameter": k,
        "omega_c": omega_c,
        "omega_bd": omega_bd,
        # docs/model.md 1: the casing's forward wave meets the disk's counter-rotating wave
        "critical_speed_analytic": critical_speed(omega_c, omega_bd, k),
    }
    if disk.families is not None and casing.families is not None:
        # the lowest few frequencies of each nodal diameter (pairs once), lowest first
        out["families"] = {m.name: {str(int(kk)): [float(w) for w in row]
                                    for kk, row in zip(m.ks, m.families, strict=True)}
                           for m in (casing, disk)}
    return out


# "rom": the 2D model's modes stage computes the vectors of the case's basis (fem.bases)
STAGE = Stage(name="modes", sections=("model", "disk", "casing", "beam", "fem", "rom"),
              packages=("meshing", "beam", "fem", "rom"), inputs=inputs, outputs=outputs,
              run=run)
