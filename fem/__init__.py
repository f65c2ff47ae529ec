"""The 2D continuum model: plane-stress elasticity with dolfinx, cyclic-sector modes with SLEPc.

``fem.compat`` holds every dolfinx-version-specific call; the rest is written once.
"""

import logging

# dolfinx compiles its forms with setuptools on first use, whose build log configures the root
# logger at INFO and prints every compiler line: a handler of our own on the root logger
# (warnings and errors to stderr) comes first, so that a cold compile stays quiet
if not logging.getLogger().handlers:
    _handler = logging.StreamHandler()
    _handler.setLevel(logging.WARNING)
    logging.getLogger().addHandler(_handler)

from fem.modes import (  # noqa: E402
    CyclicModes,
    Material,
    cyclic_modes,
    full_annulus_modes,
    nodal_diameters,
)

__all__ = ["CyclicModes", "Material", "cyclic_modes", "full_annulus_modes", "nodal_diameters"]
