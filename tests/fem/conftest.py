"""Shared geometry and coarse meshes for the 2D-model tests (Table 1 values, docs/model.md 2)."""

import pytest

from meshing.geometry import BladedDisk, Casing

# Table 1 (docs/model.md 2); blade length and hub radius are ours (the schema defaults' order)
DISK = BladedDisk(n_blades=22, tip_radius=0.4795, blade_length=0.2, blade_thickness=0.01,
                  width=0.1, curvature=1.0, lean=0.2, hub_radius=0.2)
CASING = Casing(radius=0.4895, thickness=0.01, width=0.1)
STEEL = dict(young=210e9, poisson=0.3, density=7800.0, width=0.1)
ALUMINIUM = dict(young=70e9, poisson=0.3, density=2800.0, width=0.1)


@pytest.fixture(scope="session")
def disk_geometry():
    return DISK


@pytest.fixture(scope="session")
def casing_geometry():
    return CASING
