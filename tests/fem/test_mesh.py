"""gmsh meshes: periodic cuts, node groups, full meshes by rotation, .msh round trip."""

import math

import numpy as np
import pytest

from meshing.geometry import blade_line
from meshing.mesh import (
    casing_sector_mesh,
    disk_sector_mesh,
    full_mesh,
    read_msh,
    rotation,
    write_msh,
)
from tests.fem.conftest import CASING, DISK


def _areas(mesh):
    p, c = mesh.points, mesh.cells[:, :3]
    v1, v2 = p[c[:, 1]] - p[c[:, 0]], p[c[:, 2]] - p[c[:, 0]]
    return 0.5 * (v1[:, 0] * v2[:, 1] - v1[:, 1] * v2[:, 0])


@pytest.fixture(scope="module", params=[1, 2])
def disk_sector(request):
    return disk_sector_mesh(DISK, mesh_size=0.03, blade_mesh_size=0.01, order=request.param)


@pytest.fixture(scope="module")
def casing_sector():
    return casing_sector_mesh(CASING, n_sectors=40, mesh_size=0.005, order=2)


def test_sector_cuts_match_under_rotation(disk_sector, casing_sector):
    for mesh in (disk_sector, casing_sector):
        left, right = mesh.groups["left_cut"], mesh.groups["right_cut"]
        assert len(left) >= 3
        turned = mesh.points[left] @ rotation(mesh.sector_angle).T
        np.testing.assert_allclose(mesh.points[right], turned, atol=1e-12)


def test_disk_groups(disk_sector):
    pts = disk_sector.points
    (tip,) = disk_sector.groups["tips"]
    # the tip point of blade 0 is (R_b, 0) (meshing.geometry: blade_line at xi = 1)
    np.testing.assert_allclose(pts[tip], [DISK.tip_radius, 0.0], atol=1e-12)
    hub_r = np.hypot(*pts[disk_sector.groups["hub"]].T)
    np.testing.assert_allclose(hub_r, DISK.hub_radius, rtol=1e-12)
    # nothing below the hub or beyond the tips
    r = np.hypot(*pts.T)
    assert r.min() > DISK.hub_radius * (1 - 1e-12)
    assert r.max() < DISK.tip_radius + DISK.blade_thickness


def test_full_disk_mesh(disk_sector):
    full = full_mesh(disk_sector)
    n = DISK.n_blades
    m = len(disk_sector.points) - len(disk_sector.groups["right_cut"])
    assert len(full.points) == n * m
    assert len(full.cells) == n * len(disk_sector.cells)
    # every node used, no duplicated node (merged cuts)
    assert len(np.unique(full.cells)) == len(full.points)
    from scipy.spatial import cKDTree
    assert len(cKDTree(full.points).query_pairs(1e-9)) == 0
    # tips in blade order at theta_j = 2 pi j / N (docs/model.md 3.1)
    theta = 2 * np.pi * np.arange(n) / n
    np.testing.assert_allclose(full.points[full.groups["tips"]],
                               DISK.tip_radius * np.stack([np.cos(theta), np.sin(theta)], 1),
                               atol=1e-12)
    # the mesh covers the annulus hub..root plus N blades of area h_b * (arc length of the
    # reference line, root to tip), to the chord error of the coarse mesh (hub and root
    # circles in 3 cm chords lose sum (2/3) h (h^2 / 8 r) ~ 3e-3 of the area)
    line = blade_line(DISK, np.linspace(0.0, 1.0, 2001))
    length = np.linalg.norm(np.diff(line, axis=0), axis=1).sum()
    area = np.abs(_areas(full)).sum()
    annulus = math.pi * (DISK.root_radius**2 - DISK.hub_radius**2)
    blades = n * DISK.blade_thickness * length
    assert abs(area - annulus - blades) / (annulus + blades) < 5e-3


def test_casing_mesh(casing_sector):
    full = full_mesh(casing_sector)
    # straight-sided triangles under-estimate the ring area by the chord segments; corners
    # alone (3 nodes) give area pi (ro^2 - ri^2) (1 - O((a/n_arc)^2))
    ring = math.pi * (CASING.outer_radius**2 - CASING.inner_radius**2)
    area = np.abs(_areas(full)).sum()
    assert 0 < (ring - area) / ring < 1e-3
    contact = full.groups["contact"]
    np.testing.assert_allclose(np.hypot(*full.points[contact].T), CASING.inner_radius,
                               rtol=1e-12)
    phi = np.sort(np.mod(np.arctan2(*full.points[contact][:, ::-1].T), 2 * np.pi))
    np.testing.assert_allclose(np.diff(phi), 2 * np.pi / len(phi), atol=1e-12)


def test_msh_round_trip(tmp_path, disk_sector):
    full = full_mesh(disk_sector)
    for mesh, name in ((disk_sector, "sector.msh"), (full, "full.tmp")):
        write_msh(tmp_path / name, mesh)
        back = read_msh(tmp_path / name)
        np.testing.assert_allclose(back.points, mesh.points, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(back.cells, mesh.cells)
        assert back.sector == mesh.sector and back.n_sectors == mesh.n_sectors
        assert back.groups.keys() == mesh.groups.keys()
        for key in mesh.groups:
            np.testing.assert_array_equal(back.groups[key], mesh.groups[key])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full.tmp", "sector.msh"]


def test_bad_input(tmp_path):
    with pytest.raises(ValueError, match="no such mesh file"):
        read_msh(tmp_path / "missing.msh")
    (tmp_path / "bad.msh").write_text("not a mesh")
    with pytest.raises(ValueError, match="bad.msh"):
        read_msh(tmp_path / "bad.msh")
    with pytest.raises(ValueError, match="element order"):
        casing_sector_mesh(CASING, n_sectors=40, mesh_size=0.005, order=3)
