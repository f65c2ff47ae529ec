"""Plane-stress modes with dolfinx + SLEPc: assembly invariants, the thin ring, sector = full
annulus, the pairs, and the mesh-convergence rates."""

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from fem import Material, cyclic_modes  # noqa: E402
from fem.assemble import elasticity_matrices  # noqa: E402
from fem.cyclic import (  # noqa: E402
    CyclicReduction,
    cyclic_transformation,
    full_matrix,
    reduce,
    sector_layout,
)
from meshing.mesh import casing_sector_mesh, disk_sector_mesh, full_mesh  # noqa: E402
from tests.fem.checks import assert_sector_matches_full_annulus  # noqa: E402
from tests.fem.conftest import ALUMINIUM, CASING, DISK, STEEL  # noqa: E402

pytestmark = pytest.mark.fem


def thin_ring(k):
    """docs/model.md 2: omega_k = sqrt(E I / (rho A R^4)) k (k^2 - 1) / sqrt(k^2 + 1)."""
    e, rho, w, h, r = (ALUMINIUM["young"], ALUMINIUM["density"], CASING.width,
                       CASING.thickness, CASING.radius)
    return math.sqrt(e * w * h**3 / 12 / (rho * w * h * r**4)) * k * (k * k - 1) / math.sqrt(
        k * k + 1)


@pytest.fixture(scope="module")
def casing_sector():
    return casing_sector_mesh(CASING, n_sectors=40, mesh_size=0.005, order=2)


@pytest.fixture(scope="module")
def disk_sector():
    return disk_sector_mesh(DISK, mesh_size=0.03, blade_mesh_size=0.01, order=2)


def test_assembly_invariants(casing_sector):
    full = full_mesh(casing_sector)
    K, M = elasticity_matrices(full.points, full.cells, degree=2, **ALUMINIUM)
    x, y = full.points.T
    tx, ty, rot = (np.zeros(K.shape[0]) for _ in range(3))
    tx[0::2], ty[1::2] = 1.0, 1.0
    rot[0::2], rot[1::2] = -y, x
    # total mass rho w pi (ro^2 - ri^2); the P2 triangles follow the circles to ~(h/R)^4
    ring = math.pi * (CASING.outer_radius**2 - CASING.inner_radius**2)
    mass = ALUMINIUM["density"] * ALUMINIUM["width"] * ring
    assert tx @ M @ tx == pytest.approx(mass, rel=1e-7)
    assert ty @ M @ ty == pytest.approx(mass, rel=1e-7)
    assert abs(tx @ M @ ty) < 1e-10 * mass
    # rigid motions cost no strain energy
    scale = abs(K).max()
    for v in (tx, ty, rot):
        assert np.abs(K @ v).max() < 1e-9 * scale * np.abs(v).max()
    # the full matrices are the sector's turned copies (the mesh is the turned sector)
    Ks, Ms = elasticity_matrices(casing_sector.points, casing_sector.cells, degree=2,
                                 **ALUMINIUM)
    layout = sector_layout(len(casing_sector.points), casing_sector.groups["left_cut"],
                           casing_sector.groups["right_cut"], [], casing_sector.sector_angle)
    assert abs(full_matrix(layout, 40, Ks) - K).max() < 1e-10 * scale
    assert abs(full_matrix(layout, 40, Ms) - M).max() < 1e-10 * abs(M).max()


def test_fast_reduction_equals_transformation(disk_sector):
    """K_k from the six precomputed terms equals T^T diag(K, K) T built for that k."""
    K, M = elasticity_matrices(disk_sector.points, disk_sector.cells, degree=2, **STEEL)
    layout = sector_layout(len(disk_sector.points), disk_sector.groups["left_cut"],
                           disk_sector.groups["right_cut"], disk_sector.groups["hub"],
                           disk_sector.sector_angle)
    fast = CyclicReduction(layout, K, M)
    for k in (1, 4, 10):
        Kk, Mk = reduce(K, M, cyclic_transformation(layout, k))
        Kf, Mf = fast.matrices(k)
        assert abs(Kf - Kk).max() < 1e-12 * abs(Kk).max()
        assert abs(Mf - Mk).max() < 1e-12 * abs(Mk).max()
        assert abs(Kf - Kf.T).max() < 1e-12 * abs(Kk).max()  # symmetric


def test_casing_against_thin_ring(casing_sector):
    ks = range(2, 7)
    res = cyclic_modes(casing_sector, material=Material(**ALUMINIUM), ks=ks, k=3)
    ref = np.array([thin_ring(k) for k in ks])
    err = res.omega[:, 0] / ref - 1
    # the thin-ring formula neglects shear and rotary inertia: the continuum is slightly
    # softer, more so for higher k (O((k h / R)^2))
    assert np.all(np.abs(err) < 0.01), err
    assert np.all(err < 0) and np.all(np.diff(np.abs(err)) > 0), err


@pytest.mark.slow
@pytest.mark.parametrize("which", ["disk", "casing"])
def test_sector_equals_full_annulus(which, disk_sector, casing_sector):
    if which == "disk":
        sector, mat, ks, clamp = disk_sector, Material(**STEEL), range(1, 11), "hub"
    else:
        sector, mat, ks, clamp = casing_sector, Material(**ALUMINIUM), range(2, 9), None
    assert_sector_matches_full_annulus(sector, mat, ks, clamp)


def test_pair_properties(disk_sector):
    k, n = 3, DISK.n_blades
    res = cyclic_modes(disk_sector, material=Material(**STEEL), ks=[k], k=k, clamp="hub")
    P, M, K = res.pair, res.mass, res.stiffness
    w1, w2 = res.omega[0]
    assert w2 == pytest.approx(w1, rel=1e-8)  # degenerate pair
    np.testing.assert_allclose(P.T @ M @ P, np.eye(2), atol=1e-10)  # M-orthonormal
    np.testing.assert_allclose(P.T @ K @ P / w1**2, np.eye(2), atol=1e-7)
    # clamped hub: zero displacement there
    full = full_mesh(disk_sector)
    hub = full.groups["hub"]
    assert np.abs(P.reshape(-1, 2, 2)[hub]).max() == 0.0
    # radial tip pattern: mode 1 ~ cos(k theta + phi), mode 2 ~ sin(k theta + phi), i.e.
    # mode 2 is mode 1 turned by pi / (2 k) counter-clockwise (the beam model's convention)
    theta = 2 * np.pi * np.arange(n) / n
    tips = full.groups["tips"]
    disp = P.reshape(-1, 2, 2)[tips]  # (N, xy, mode)
    radial = np.cos(theta)[:, None] * disp[:, 0] + np.sin(theta)[:, None] * disp[:, 1]
    c = np.exp(-1j * k * theta) @ radial  # k-th harmonic of each mode
    assert abs(c[0]) > 0.1 * np.abs(radial[:, 0]).max() * n
    assert c[1] == pytest.approx(-1j * c[0], rel=1e-8)
    # no other harmonic in a k-nodal-diameter mode (1e-9: rounding)
    spectrum = np.abs(np.fft.fft(radial[:, 0]))
    others = np.delete(spectrum, [k, n - k])
    assert others.max() < 1e-9 * spectrum.max()


def _fit_slope(h, err):
    return np.polyfit(np.log(h), np.log(err), 1)[0]


@pytest.mark.slow
def test_casing_convergence_rates():
    """Frequency error against a fine P2 mesh: O(h^2) for P1, O(h^4) for P2 (eigenvalue
    error of Lagrange elements of degree p is O(h^(2p)))."""
    mat, k = Material(**ALUMINIUM), 3
    fine = casing_sector_mesh(CASING, n_sectors=40, mesh_size=0.01 / 12, order=2)
    ref = cyclic_modes(fine, material=mat, ks=[k], k=k).omega[0, 0]
    for order, sizes, expected in ((1, [0.01 / 2, 0.01 / 4, 0.01 / 8], 2.0),
                                   (2, [0.01 / 2, 0.01 / 3, 0.01 / 4], 4.0)):
        errs = []
        for h in sizes:
            mesh = casing_sector_mesh(CASING, n_sectors=40, mesh_size=h, order=order)
            errs.append(cyclic_modes(mesh, material=mat, ks=[k], k=k).omega[0, 0] / ref - 1)
        errs = np.array(errs)
        assert np.all(errs > 0)  # conforming elements: from above
        assert _fit_slope(np.array(sizes), errs) == pytest.approx(expected, abs=0.35), errs
