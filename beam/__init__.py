"""The paper's 1D beam model (docs/model.md 3.1): element matrices, assembly, modes by nodal
diameter.

Depends on numpy, scipy and the geometry in ``meshing.geometry`` only.
"""

from beam.cyclic import cyclic_eigen, cyclic_matrix, expand, mass_normalise, orient, sector_blocks
from beam.elements import frame_global, frame_local, frame_rotation, hermite, ring_element
from beam.modes import BeamModes, lowest_frequencies, nodal_diameter_modes
from beam.structures import BeamStructure, blade_matrices, bladed_disk, ring

__all__ = [
    "BeamModes",
    "BeamStructure",
    "blade_matrices",
    "bladed_disk",
    "cyclic_eigen",
    "cyclic_matrix",
    "expand",
    "frame_global",
    "frame_local",
    "frame_rotation",
    "hermite",
    "lowest_frequencies",
    "mass_normalise",
    "nodal_diameter_modes",
    "orient",
    "ring",
    "ring_element",
    "sector_blocks",
]
