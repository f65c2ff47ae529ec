"""The 2D model's richer bases (fem.bases): invariants and references computed independently.

References: the static interface flexibility S K^-1 S^T by a direct sparse solve of the
full annulus (scipy's LU, no cyclic reduction); the eigenmodes by fem.cyclic_modes (the pair
solver, tested against the full annulus in test_modes.py) and by the full annulus itself.
"""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

pytest.importorskip("dolfinx")

from fem import Material, cyclic_modes, nodal_diameters  # noqa: E402
from fem.bases import craig_bampton, diameter_modes  # noqa: E402
from fem.cyclic import full_matrix, sector_layout  # noqa: E402
from fem.modes import sector_matrices  # noqa: E402
from meshing.mesh import casing_sector_mesh, disk_sector_mesh, full_mesh  # noqa: E402
from modalrub.stages._modes_fem import face_interpolation, interface_operators  # noqa: E402

from .conftest import ALUMINIUM, CASING, DISK, STEEL  # noqa: E402

pytestmark = pytest.mark.fem
STEEL_M, ALU_M = Material(**STEEL), Material(**ALUMINIUM)


@pytest.fixture(scope="module")
def disk():
    sector = disk_sector_mesh(DISK, mesh_size=0.04, blade_mesh_size=0.02, order=2)
    full = full_mesh(sector)
    theta = 2 * np.pi * np.arange(DISK.n_blades) / DISK.n_blades
    rows = sp.vstack(interface_operators(full.groups["tips"], theta, 2 * len(full.points)),
                     format="csr")
    layout = sector_layout(len(sector.points), sector.groups["left_cut"],
                           sector.groups["right_cut"], sector.groups["hub"],
                           sector.sector_angle)
    K, M = sector_matrices(sector, STEEL_M)
    Kf, Mf = full_matrix(layout, sector.n_sectors, K), full_matrix(layout, sector.n_sectors, M)
    return sector, full, rows, Kf.tocsr(), Mf.tocsr()


@pytest.fixture(scope="module")
def disk_cb(disk):
    sector, _, rows, _, _ = disk
    return craig_bampton(sector, material=STEEL_M, clamp="hub", interface=rows,
                         diameters=range(0, DISK.n_blades // 2 + 1))


def _held(full_size, clamp_nodes):
    """The dofs not clamped."""
    free = np.setdiff1d(np.arange(full_size),
                        (2 * np.asarray(clamp_nodes)[:, None] + np.arange(2)).ravel())
    return free


def test_craig_bampton_reproduces_the_static_tip_flexibility(disk, disk_cb):
    sector, full, rows, K, M = disk
    b = disk_cb
    # 2 interface dof per blade (radial, tangential): one constraint mode each
    assert b.vectors.shape[1] == 2 * DISK.n_blades
    # mass-orthonormal and K-diagonal on the full annulus
    np.testing.assert_allclose(b.vectors.T @ (M @ b.vectors), np.eye(b.omega.size), atol=1e-9)
    np.testing.assert_allclose(b.vectors.T @ (K @ b.vectors), np.diag(b.omega**2),
                               atol=1e-8 * b.omega.max() ** 2)
    # S K^-1 S^T by a direct sparse solve of the full annulus, hub clamped
    free = _held(K.shape[0], full.groups["hub"])
    X = spla.splu(K[free][:, free].tocsc()).solve(np.asarray(rows[:, free].T.todense()))
    direct = rows[:, free] @ X
    phi_s = rows @ b.vectors
    modal = phi_s @ np.diag(b.omega ** -2.0) @ phi_s.T
    assert np.abs(modal - direct).max() < 1e-8 * np.abs(direct).max()


def test_every_vector_is_the_nodal_diameter_it_is_labelled(disk, disk_cb):
    sector, full, *_ = disk
    nd = nodal_diameters(disk_cb.vectors, DISK.n_blades, sector.sector_angle)
    np.testing.assert_array_equal(nd, disk_cb.nd)
    # 0 and N/2 single (one per interface dof of a sector), the others in pairs
    counts = np.bincount(disk_cb.nd, minlength=DISK.n_blades // 2 + 1)
    assert counts[0] == 2 and counts[-1] == 2 and set(counts[1:-1]) == {4}


def test_diameter_modes_are_the_pair_solver_s(disk):
    sector, full, _, K, M = disk
    ks = range(1, 6)
    e = diameter_modes(sector, material=STEEL_M, clamp="hub", diameters=ks, count=2)
    ref = cyclic_modes(sector, material=STEEL_M, ks=ks, k=2, clamp="hub")
    for i, k in enumerate(ks):
        w = e.omega[e.nd == k]
        assert w.size == 4  # two frequencies, each a pair
        np.testing.assert_allclose(w[:2], ref.omega[i], rtol=1e-9)
    # each vector an eigenvector of the full annulus (its free dofs: the hub's carry the
    # reactions), mass-normalised
    v = e.vectors
    np.testing.assert_allclose(v.T @ (M @ v), np.eye(v.shape[1]), atol=1e-9)
    free = _held(K.shape[0], full.groups["hub"])
    resid = (K @ v - (M @ v) * e.omega**2)[free]
    assert np.abs(resid).max() < 1e-6 * np.abs(K @ v).max()


def test_diameter_modes_up_to_a_frequency_hold_every_mode_below_it(disk):
    sector, *_ = disk
    top = 3000.0
    e = diameter_modes(sector, material=STEEL_M, clamp="hub", diameters=[3], max_frequency=top)
    more = diameter_modes(sector, material=STEEL_M, clamp="hub", diameters=[3], count=12)
    below = more.omega[more.omega <= top]
    assert below.size < more.omega.size  # the count solve reaches past the cap
    np.testing.assert_allclose(e.omega, below, rtol=1e-9)


def test_casing_sets_leave_the_rigid_body_motions_out():
    sector = casing_sector_mesh(CASING, n_sectors=16, mesh_size=0.04, order=2)
    full = full_mesh(sector)
    phi = 2 * np.pi * np.arange(48) / 48
    weights = face_interpolation(full.points, full.cells, full.groups["contact"], phi)
    rows = sp.vstack(interface_operators(weights, phi, 2 * len(full.points)), format="csr")
    every = range(0, 9)
    e = diameter_modes(sector, material=ALU_M, clamp=None, diameters=every, count=2)
    b = craig_bampton(sector, material=ALU_M, clamp=None, interface=rows, diameters=every)
    layout = sector_layout(len(sector.points), sector.groups["left_cut"],
                           sector.groups["right_cut"], [], sector.sector_angle)
    K, M = sector_matrices(sector, ALU_M)
    Mf = full_matrix(layout, 16, M)
    # rigid-body motions of the free ring: two translations and the rotation (closed form)
    x, y = full.points[:, 0], full.points[:, 1]
    rigid = np.zeros((2 * len(x), 3))
    rigid[0::2, 0] = 1.0
    rigid[1::2, 1] = 1.0
    rigid[0::2, 2], rigid[1::2, 2] = -y, x
    for basis in (e, b):
        assert basis.omega.min() > 1.0
        coupling = rigid.T @ (Mf @ basis.vectors)
        assert np.abs(coupling).max() < 1e-8 * np.sqrt(np.abs(rigid.T @ (Mf @ rigid)).max())
    # the free ring's flexibility on its flexible modes (inertia relief), S Phi Lambda^-1
    # Phi^T S^T, from a dense eigendecomposition of the full annulus: the Craig-Bampton
    # basis, whose constraint modes are the shifted static responses to the loads' flexible
    # part, reproduces it
    lam, phi = sla.eigh(full_matrix(layout, 16, K).toarray(), Mf.toarray())
    flexible = np.sqrt(np.clip(lam, 0, None)) > 1.0
    ref = (rows @ phi[:, flexible]) @ np.diag(1 / lam[flexible]) @ (rows @ phi[:, flexible]).T
    ps = rows @ b.vectors
    cb = ps @ np.diag(b.omega ** -2.0) @ ps.T
    # measured 3.4e-7 (the shifted solve's span is not K^+ S^T exactly); 2.2e-6 when the
    # loads' rigid part was left in and the rank cut dropped flexible directions
    assert np.abs(cb - ref).max() < 1e-6 * np.abs(ref).max()
    # the lowest flexible casing mode is the k = 2 ring bending pair, in both sets; the
    # Craig-Bampton value is a Ritz value, an upper bound of the eigenvalue
    assert set(e.nd[:2]) == {2} and set(b.nd[:2]) == {2}
    assert np.all(b.omega[:2] >= e.omega[:2] * (1 - 1e-12))
    np.testing.assert_allclose(b.omega[:2], e.omega[:2], rtol=1e-4)
