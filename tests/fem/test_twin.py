"""The 2D twin of the paper case (cases/paper-n22-k4-fem, the laced disk; docs/fem.md): its disk
family against the beam model, its casing critical speeds against the paper, sector = full
annulus on the laced mesh, and the laced sector mesh's invariants."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from fem import Material, cyclic_modes, full_annulus_modes  # noqa: E402
from meshing.geometry import blade_line  # noqa: E402
from meshing.mesh import casing_sector_mesh, disk_sector_mesh, rotation  # noqa: E402
from modalrub.schema import load_case  # noqa: E402
from modalrub.stages import _modes_beam, geometry  # noqa: E402

pytestmark = pytest.mark.fem

CASES = Path(__file__).resolve().parents[2] / "cases"
# Legrand, Pierre, Cartraud, Lombard 2009: the casing's critical speeds Omega_ct =
# (omega_c + omega_bd) / k for N = 22 (quoted in docs/model.md section 2), rad/s
PAPER_CT = {3: 301.56, 4: 343.58, 5: 390.37}
DISK_KS = range(2, 11)


def _material(section):
    return Material(young=section.young, poisson=section.poisson, density=section.density,
                    width=section.width)


def _sector(case, scale=1.0):
    """The case's disk sector mesh (the mesh stage's sizes, times ``scale``)."""
    f = case.fem
    disk, _ = geometry(case)
    return disk_sector_mesh(disk, mesh_size=scale * f.disk_mesh_size,
                            blade_mesh_size=scale * f.blade_mesh_size, order=f.element_order,
                            corner_refinement=f.corner_refinement)


@pytest.fixture(scope="module")
def twin():
    return load_case(CASES / "paper-n22-k4-fem")


@pytest.fixture(scope="module")
def twin_sector(twin):
    return _sector(twin)


@pytest.fixture(scope="module")
def twin_disk(twin, twin_sector):
    """Lowest disk frequency by nodal diameter, k = 2 .. 10, at the case's mesh (rad/s)."""
    res = cyclic_modes(twin_sector, material=_material(twin.disk), ks=DISK_KS, k=4,
                       clamp="hub")
    return dict(zip(res.ks.tolist(), res.omega[:, 0], strict=True))


@pytest.fixture(scope="module")
def twin_casing(twin):
    """The FEM casing's lowest frequency for k = 3, 4, 5 at the case's mesh (rad/s)."""
    f = twin.fem
    _, casing = geometry(twin)
    mesh = casing_sector_mesh(casing, n_sectors=f.casing_sectors, mesh_size=f.casing_mesh_size,
                              order=f.element_order)
    res = cyclic_modes(mesh, material=_material(twin.casing), ks=sorted(PAPER_CT), k=4)
    return dict(zip(res.ks.tolist(), res.omega[:, 0], strict=True))


def test_disk_follows_the_beam_model(twin_disk):
    # The reference is the beam model of cases/paper-n22-k4, the paper's 1D model with its root
    # springs calibrated to the paper's critical speeds (docs/calibration.md), computed live:
    # the twin's laced disk was fitted to it (docs/scripts/calibrate_fem.py, within 0.5%).
    beam_disk, _ = _modes_beam.compute(load_case(CASES / "paper-n22-k4"))
    err = {k: twin_disk[k] / beam_disk.frequency(k) - 1 for k in DISK_KS}
    assert all(abs(e) < 0.03 for e in err.values()), err


def test_casing_critical_speeds_match_the_paper(twin_disk, twin_casing):
    # the FEM casing with the FEM disk: each model's own frequency tables
    ct = {k: (twin_casing[k] + twin_disk[k]) / k for k in PAPER_CT}
    err = {k: ct[k] / PAPER_CT[k] - 1 for k in PAPER_CT}
    assert all(abs(e) < 0.01 for e in err.values()), (ct, err)


def test_sector_equals_full_annulus_laced(twin):
    """fem.cyclic_modes against fem.full_annulus_modes on the same laced sector mesh (coarse:
    the case's sizes times 2), as tests/fem/test_modes.py does for the solid annulus."""
    sector = _sector(twin, scale=2.0)
    mat, ks = _material(twin.disk), range(1, 11)
    cyc = cyclic_modes(sector, material=mat, ks=ks, k=4, clamp="hub")
    full = full_annulus_modes(sector, material=mat, ks=ks, k=4, clamp="hub")
    np.testing.assert_array_equal(cyc.ks, full.ks)
    # same mesh, same operator: only the eigensolver tolerance separates them
    np.testing.assert_allclose(cyc.omega, full.omega, rtol=1e-6)
    P, Q = cyc.pair, full.pair
    overlap = Q.T @ (cyc.mass @ P)
    np.testing.assert_allclose(np.linalg.svd(overlap, compute_uv=False), 1.0, atol=1e-5)


def _p2_area(mesh):
    """Area of each 6-node triangle through its isoparametric map (det J is quadratic: the
    3-point rule is exact), so that the curved P2 edges count."""
    quad = ((1 / 6, 1 / 6), (2 / 3, 1 / 6), (1 / 6, 2 / 3))
    x = mesh.points[mesh.cells]  # (c, 6, 2), gmsh order: corners 0 1 2, mid-edges 01 12 20
    area = np.zeros(len(mesh.cells))
    for s, t in quad:
        r = 1 - s - t
        ds = np.array([1 - 4 * r, 4 * s - 1, 0.0, 4 * (r - s), 4 * t, -4 * t])
        dt = np.array([1 - 4 * r, 0.0, 4 * t - 1, -4 * s, 4 * s, 4 * (r - t)])
        js, jt = np.einsum("i,cij->cj", ds, x), np.einsum("i,cij->cj", dt, x)
        area += (js[:, 0] * jt[:, 1] - js[:, 1] * jt[:, 0]) / 6
    return area


def _strip(radius, half):
    """Area of {|y| <= half, x > 0, x^2 + y^2 <= radius^2}: int sqrt(R^2 - y^2) dy, |y| <= h."""
    return half * math.sqrt(radius**2 - half**2) + radius**2 * math.asin(half / radius)


def test_laced_sector_mesh(twin, twin_sector):
    disk, _ = geometry(twin)
    mesh, a = twin_sector, disk.sector_angle
    rh, rr, half = disk.hub_radius, disk.root_radius, disk.shank_thickness / 2
    ri = disk.ring_radius - disk.ring_thickness / 2
    ro = disk.ring_radius + disk.ring_thickness / 2
    pts = mesh.points
    r, theta = np.hypot(*pts.T), np.arctan2(pts[:, 1], pts[:, 0])
    left, right = mesh.groups["left_cut"], mesh.groups["right_cut"]

    # the cuts: radial segments through the ring only, paired by the rotation a
    np.testing.assert_allclose(pts[right], pts[left] @ rotation(a).T, atol=1e-12)
    assert np.all((r[left] > ri * (1 - 1e-12)) & (r[left] < ro * (1 + 1e-12)))
    assert np.ptp(theta[left]) < 1e-12
    mid = float(theta[left][0]) + a / 2  # the shank's axis: half a sector from each cut

    # the hub group: on the hub circle, across the shank's foot only (corner to corner)
    hub = mesh.groups["hub"]
    assert len(hub) >= 3
    np.testing.assert_allclose(r[hub], rh, rtol=1e-12)
    across = rh * np.sin(theta[hub] - mid)  # distance from the shank's axis
    assert np.all(np.cos(theta[hub] - mid) > 0)
    assert np.abs(across).max() <= half * (1 + 1e-9)
    np.testing.assert_allclose([across.min(), across.max()], [-half, half], atol=1e-12)
    assert r.min() > rh * (1 - 1e-12)  # nothing below the hub

    # area = shank + ring segment + blade, closed forms:
    # - shank: the strip of half-width t_s / 2 about the radial axis between the hub and the
    #   root circles, less its part inside the ring (counted with the ring);
    # - ring segment of the sector: (a / 2) (r_o^2 - r_i^2);
    # - blade: h_b times the arc length of the reference line, root to tip (tests/fem/
    #   test_mesh.py), plus the sliver between the root circle and the normal to the line at
    #   its root point, h_b^3 / (24 R_r) (the circle falls s^2 / (2 R_r) below that normal).
    shank = _strip(rr, half) - _strip(rh, half) - (_strip(ro, half) - _strip(ri, half))
    ring = 0.5 * a * (ro**2 - ri**2)
    line = blade_line(disk, np.linspace(0.0, 1.0, 20001))
    length = np.linalg.norm(np.diff(line, axis=0), axis=1).sum()
    blade = disk.blade_thickness * length + disk.blade_thickness**3 / (24 * rr)
    area = _p2_area(mesh)
    assert np.all(area < 0) or np.all(area > 0)  # one orientation, no inverted element
    # the P2 edges follow circles and the blade splines to ~1e-6 of the area; the ring is
    # ~1% of it, so 5e-6 checks the ring segment to better than 0.1%
    expected = shank + ring + blade
    assert abs(np.abs(area).sum() - expected) < 5e-6 * expected, (
        np.abs(area).sum(), shank, ring, blade)


def test_twin_has_the_beam_case_blades(twin):
    beam = load_case(CASES / "paper-n22-k4")
    fem_only = {"hub_radius", "shank_thickness", "ring_radius", "ring_thickness", "poisson"}
    for field in dataclasses.fields(beam.disk):
        if field.name not in fem_only:
            assert getattr(twin.disk, field.name) == getattr(beam.disk, field.name), field.name
    assert twin.casing == dataclasses.replace(beam.casing, poisson=twin.casing.poisson)
    assert geometry(twin)[0].laced
