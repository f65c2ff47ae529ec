"""The 2D continuum model: plane-stress elasticity with dolfinx, cyclic-sector modes with SLEPc.

``fem.compat`` holds every dolfinx-version-specific call; the rest is written once.
"""

from fem.modes import CyclicModes, Material, cyclic_modes, full_annulus_modes, nodal_diameters

__all__ = ["CyclicModes", "Material", "cyclic_modes", "full_annulus_modes", "nodal_diameters"]
