"""The ``modes`` stage for the 1D beam model (``model = "beam"`` and ``"beam-full"``).

Builds the bladed disk and the casing ring of ``beam`` from the case and returns their
frequency tables and retained k-nodal-diameter pairs as ``rom.StructureModes``, with the full
mass and stiffness matrices (the physical contact correction and the full-order reference use
them). The disk's interface points are the N blade tips in blade order, radial / tangential in
the blade's polar frame at its tip (rotating frame); the casing's are the ring nodes, with the
Hermite slope operators (fixed frame).
"""

from __future__ import annotations

import numpy as np

from beam import BeamModes, BeamStructure, bladed_disk, nodal_diameter_modes, ring
from modalrub.errors import CaseError
from modalrub.schema import Case
from modalrub.stages import geometry
from rom import StructureModes

__all__ = ["compute", "build_structures"]


def build_structures(case: Case) -> tuple[BeamStructure, BeamStructure]:
    """The assembled (disk, casing) beam structures of a case."""
    d, c, b = case.disk, case.casing, case.beam
    disk, casing = geometry(case)
    disk_beam = bladed_disk(disk, n_nodes=b.blade_nodes, young=d.young, density=d.density,
                            root_radial=b.root_radial_stiffness,
                            root_tangential=b.root_tangential_stiffness,
                            root_rotational=b.root_rotational_stiffness,
                            coupling=b.coupling_stiffness)
    casing_beam = ring(casing, n_elements=b.casing_elements, young=c.young, density=c.density)
    return disk_beam, casing_beam


def _structure_modes(s: BeamStructure, m: BeamModes, damping: float, interpolation: str,
                     extra: dict) -> StructureModes:
    disp = (s.displacement_op @ m.pair).reshape(s.points.shape[0], 2, 2)
    info = dict(s.info, oriented_by=m.oriented_by, **extra)
    return StructureModes(
        name=s.name, model="beam", ks=m.ks, frequencies=m.frequencies, k=m.k,
        omega=m.omega, damping=float(damping), pair=m.pair, angles=s.angles,
        radius=float(s.radius), interpolation=interpolation, radial_op=s.radial_op,
        tangential_op=s.tangential_op, radial_slope_op=s.radial_slope_op,
        tangential_slope_op=s.tangential_slope_op, mass=s.mass, stiffness=s.stiffness,
        stress_op=s.stress_op, stress_angles=s.stress_angles, stress_radii=s.stress_radii,
        rotation_op=s.rotation_op, rotation_angles=s.rotation_angles,
        points=s.points, cells=s.cells, pair_displacement=disp, sectors=s.n_sectors,
        info=info)


def compute(case: Case, *, progress: bool = False) -> tuple[StructureModes, StructureModes]:
    """(disk, casing) modes of the beam model for ``case`` (about a tenth of a second).

    Frequency tables: disk k = 0 .. N/2 (the pairs are k = 1 .. N/2 - 1), casing
    k = 2 .. model.casing_max_k; the retained pair is k = model.nodal_diameter.
    """
    k = case.model.nodal_diameter
    n_el = case.beam.casing_elements
    if not 2 * case.model.casing_max_k < n_el:
        raise CaseError(case.path, "model.casing_max_k", f"expected less than "
                        f"beam.casing_elements / 2 = {n_el / 2:g} (a ring of {n_el} elements "
                        f"resolves fewer nodal diameters), got {case.model.casing_max_k}")
    disk_beam, casing_beam = build_structures(case)
    n = case.disk.n_blades
    disk = nodal_diameter_modes(disk_beam, ks=np.arange(n // 2 + 1), k=k)
    casing = nodal_diameter_modes(casing_beam, ks=np.arange(2, case.model.casing_max_k + 1),
                                  k=k)
    solver = {"solver": "cyclic sector eigenproblems (scipy eigh), one per nodal diameter"}
    return (_structure_modes(disk_beam, disk, case.disk.damping, "points", solver),
            _structure_modes(casing_beam, casing, case.casing.damping, "hermite", solver))
