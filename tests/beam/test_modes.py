"""Assembly and cyclic modes of the bladed disk and the ring: invariants and symmetries."""

import numpy as np
import pytest
import scipy.linalg as la

from beam import (
    blade_matrices,
    bladed_disk,
    cyclic_eigen,
    nodal_diameter_modes,
    ring,
    sector_blocks,
)
from meshing.geometry import BladedDisk, Casing, blade_line

# Table 1 (docs/model.md 2); blade length, lean and springs: the calibrated schema defaults
# (docs/calibration.md)
N = 22
SPRINGS = dict(root_radial=1e9, root_tangential=1.67e5, root_rotational=1.49e4, coupling=4.85e5)


def _geometry(curvature=1.0, n_blades=N):
    return BladedDisk(n_blades=n_blades, tip_radius=0.4795, blade_length=0.2,
                      blade_thickness=0.01, width=0.1, curvature=curvature, lean=0.2,
                      hub_radius=0.1)


def _disk(curvature=1.0, n_nodes=10, n_blades=N, **springs):
    return bladed_disk(_geometry(curvature, n_blades), n_nodes=n_nodes, young=210e9,
                       density=7800.0, **(SPRINGS | springs))


def _casing(n_elements=40):
    return ring(Casing(radius=0.4895, thickness=0.01, width=0.1), n_elements=n_elements,
                young=70e9, density=2800.0)


def _sector_spectrum(s):
    """All eigenvalues from the sector problems, each pair k counted twice."""
    kb, mb = sector_blocks(s.stiffness, s.n_sectors), sector_blocks(s.mass, s.n_sectors)
    out = []
    for k in range(s.n_sectors // 2 + 1):
        w = cyclic_eigen(kb, mb, k)[0]
        pair = 0 < 2 * k < s.n_sectors
        out.append(np.repeat(w, 2) if pair else w)
    return np.sort(np.concatenate(out))


@pytest.mark.parametrize("build", [lambda: _disk(n_nodes=5), lambda: _casing(16)],
                         ids=["disk", "casing"])
def test_sectors_give_the_full_annulus_spectrum(build):
    s = build()
    full = np.sqrt(np.clip(la.eigh(s.stiffness.toarray(), s.mass.toarray(),
                                   eigvals_only=True), 0, None))
    sector = _sector_spectrum(s)
    assert sector.shape == full.shape
    scale = full.max()
    np.testing.assert_allclose(sector, full, atol=1e-7 * scale, rtol=1e-7)


@pytest.mark.parametrize("build", [_disk, _casing], ids=["disk", "casing"])
def test_matrices_are_symmetric_and_block_circulant(build):
    s = build()
    nb, n = s.sector_dofs, s.n_sectors
    for a in (s.stiffness, s.mass):
        assert abs(a - a.T).max() <= 1e-12 * abs(a).max()
        dense = a.toarray()
        b0 = dense[:nb].reshape(nb, n, nb)
        for j in (1, n // 2, n - 1):
            bj = np.roll(dense[j * nb:(j + 1) * nb].reshape(nb, n, nb), -j, axis=1)
            np.testing.assert_allclose(bj, b0, atol=1e-12 * abs(dense).max())


def test_real_cyclic_system_of_model_md_has_the_same_degenerate_pairs():
    # docs/model.md 3.2: [[Y0 + Y2 cos ka, Y3 sin ka], [Y3^T sin ka, Y0 + Y2 cos ka]], with K1 the
    # coupling of sector n to n+1; its eigenvalues come twice and equal the complex ones
    s = _disk(n_nodes=6)
    kb, mb = sector_blocks(s.stiffness, N), sector_blocks(s.mass, N)
    assert np.abs(kb[2:N - 1]).max() == 0  # nearest-neighbour coupling only
    a = 2 * np.pi / N

    def real_form(b, k):
        # docs/model.md 3.2 with Y3 = Y1 - Y1^T antisymmetric; the lower-left block is the
        # transpose of the upper-right one, Y3^T sin(ka) = -Y3 sin(ka): a symmetric problem
        # (a lower-left -Y3^T sin(ka) = +Y3 sin(ka) would not be)
        y0, y1 = b[0], b[1]
        y2, y3 = y1 + y1.T, y1 - y1.T
        d = y0 + y2 * np.cos(k * a)
        form = np.block([[d, y3 * np.sin(k * a)], [y3.T * np.sin(k * a), d]])
        assert np.allclose(form, form.T, rtol=0, atol=1e-12 * np.abs(form).max())
        return form

    for k in (1, 3, 4, 10):
        lam = la.eigh(real_form(kb, k), real_form(mb, k), eigvals_only=True)[:8]
        np.testing.assert_allclose(lam[0::2], lam[1::2], rtol=1e-9)
        w = cyclic_eigen(kb, mb, k, 4)[0]
        np.testing.assert_allclose(np.sqrt(lam[0::2]), w, rtol=1e-9)


@pytest.mark.parametrize("k", [2, 3, 4, 5, 10])
@pytest.mark.parametrize("build", [_disk, _casing], ids=["disk", "casing"])
def test_retained_pair_is_orthonormal_and_oriented(build, k):
    s = build()
    m = nodal_diameter_modes(s, ks=[k], k=k)
    phi, w = m.pair, m.omega
    np.testing.assert_allclose(phi.T @ (s.mass @ phi), np.eye(2), atol=1e-10)
    np.testing.assert_allclose(phi.T @ (s.stiffness @ phi), np.diag(w**2),
                               atol=1e-8 * w.max() ** 2)
    res = s.stiffness @ phi - (s.mass @ phi) * w**2
    assert np.abs(res).max() < 1e-8 * np.abs(s.stiffness @ phi).max()
    # docs/model.md 3.3: mode 1 radial pattern A cos(k theta), mode 2 A sin(k theta), A > 0
    assert m.oriented_by == "radial"
    r = s.radial_op @ phi
    amp = np.abs(r).max()
    th = s.angles
    np.testing.assert_allclose(r[:, 0], amp * np.cos(k * th), atol=1e-9 * amp)
    np.testing.assert_allclose(r[:, 1], amp * np.sin(k * th), atol=1e-9 * amp)
    # every dof of mode 2 is that dof of mode 1 a quarter period later: per sector dof the
    # spatial harmonic k of mode 2 is -i times mode 1's (mode 1 turned by pi/(2k))
    n = s.n_sectors
    e = np.exp(-2j * np.pi * k * np.arange(n) / n)
    c1 = e @ phi[:, 0].reshape(n, -1)
    c2 = e @ phi[:, 1].reshape(n, -1)
    np.testing.assert_allclose(c2, -1j * c1, atol=1e-9 * np.abs(c1).max())


def test_casing_pair_is_turned_by_a_quarter_wave_in_space():
    # the ring's mode 2, interpolated, equals mode 1 at theta - pi/(2k): check on the plot
    # points, which sit between the nodes (Hermite interpolation error only)
    k = 4
    s = _casing(80)
    phi = nodal_diameter_modes(s, ks=[k], k=k).pair
    d = (s.displacement_op @ phi).reshape(-1, 2, 2)
    p = s.points
    th = np.arctan2(p[:, 1], p[:, 0])
    radial = d[:, 0] * np.cos(th)[:, None] + d[:, 1] * np.sin(th)[:, None]
    amp = np.abs(radial).max()
    np.testing.assert_allclose(radial[:, 0], amp * np.cos(k * th), atol=1e-3 * amp)
    np.testing.assert_allclose(radial[:, 1], amp * np.cos(k * (th - np.pi / (2 * k))),
                               atol=1e-3 * amp)


def test_straight_blades_orient_the_pair_by_the_tangential_tip_motion():
    # straight radial blades without the chord springs (which couple the roots' radial and
    # tangential motion by sin(a/2)): the tips do not move radially in the bending family
    s = _disk(curvature=0.0, coupling=0.0)
    m = nodal_diameter_modes(s, ks=[3], k=3)
    r, t = s.radial_op @ m.pair, s.tangential_op @ m.pair
    assert m.oriented_by == "tangential"
    amp = np.abs(t).max()
    assert np.abs(r).max() < 1e-6 * amp
    np.testing.assert_allclose(t[:, 0], amp * np.cos(3 * s.angles), atol=1e-9 * amp)


def test_interface_operators_see_a_rigid_translation():
    # a global translation (1, 0): radial cos(theta), tangential -sin(theta) at every point;
    # on the ring d/dxi of v = cos(theta) is -sin(theta)/R, and d/ds = l d/dxi, l = R dtheta
    c = _casing(40)
    th = c.angles
    x = np.zeros(c.ndof)
    x[0::4], x[1::4] = -np.sin(th), -np.cos(th) / c.radius
    x[2::4], x[3::4] = np.cos(th), -np.sin(th) / c.radius
    dth = 2 * np.pi / 40
    np.testing.assert_allclose(c.radial_op @ x, np.cos(th), atol=1e-14)
    np.testing.assert_allclose(c.tangential_op @ x, -np.sin(th), atol=1e-14)
    np.testing.assert_allclose(c.radial_slope_op @ x, -dth * np.sin(th), atol=1e-14)
    np.testing.assert_allclose(c.tangential_slope_op @ x, -dth * np.cos(th), atol=1e-14)
    d = c.displacement_op @ x
    np.testing.assert_allclose(d[0::2], 1.0, atol=2e-6)  # Hermite-interpolated between nodes
    np.testing.assert_allclose(d[1::2], 0.0, atol=2e-6)
    # total mass: rho A 2 pi R
    assert x @ (c.mass @ x) == pytest.approx(2800 * 0.01 * 0.1 * 2 * np.pi * 0.4895,
                                             rel=1e-5)

    s = _disk()
    th = s.angles
    y = np.zeros(s.ndof)
    nb = s.sector_dofs
    for j in range(N):  # blade frame turned by theta_j
        y[j * nb:(j + 1) * nb:3] = np.cos(th[j])
        y[j * nb + 1:(j + 1) * nb:3] = -np.sin(th[j])
    np.testing.assert_allclose(s.radial_op @ y, np.cos(th), atol=1e-14)
    np.testing.assert_allclose(s.tangential_op @ y, -np.sin(th), atol=1e-14)
    d = s.displacement_op @ y
    np.testing.assert_allclose(d[0::2], 1.0, atol=1e-14)
    np.testing.assert_allclose(d[1::2], 0.0, atol=1e-14)
    # disk mass: N blades of rho A times the polygon length through the blade line
    nodes = blade_line(_geometry(), np.linspace(0, 1, 10))
    length = np.hypot(*np.diff(nodes, axis=0).T).sum()
    assert y @ (s.mass @ y) == pytest.approx(N * 7800 * 0.01 * 0.1 * length, rel=1e-12)
    # the springs resist a translation: the chord springs do not (a rigid motion of the ring
    # of roots), so the strain energy is that of the N root-to-shaft springs
    delta = np.arctan2(nodes[0, 1], nodes[0, 0])
    energy = sum(1e9 * np.cos(t + delta) ** 2 + 1.67e5 * np.sin(t + delta) ** 2 for t in th)
    assert y @ (s.stiffness @ y) == pytest.approx(energy, rel=1e-9)


@pytest.mark.parametrize("curvature", [1.0, 0.5, 0.01, -0.5, -1.0])
def test_friction_force_moves_the_tip_radially_by_the_sign_of_curvature(curvature):
    # meshing/geometry.py: with c > 0 a force on the tip against the rotation (-e_theta)
    # pulls the tip inward; with c < 0 it pushes it outward
    geo = _geometry(curvature)
    kb, _, _ = blade_matrices(geo, n_nodes=10, young=210e9, density=7800.0)
    f = np.zeros(kb.shape[0])
    f[-2] = -1.0  # tip, tangential (the blade frame's y axis), against the rotation
    u = np.zeros_like(f)
    u[3:] = np.linalg.solve(kb[3:, 3:], f[3:])  # clamped root
    assert np.sign(u[-3]) == -np.sign(curvature)
    # the same on the assembled disk, all blades loaded (springs, no clamp)
    s = _disk(curvature)
    g = np.tile(f, N)
    v = la.solve(s.stiffness.toarray(), g, assume_a="sym")
    assert np.all(np.sign(s.radial_op @ v) == -np.sign(curvature))
    # and the radial response grows with |c| (the coupling is the curvature's)
    if abs(curvature) == 1.0:
        u_half = _tip_radial(0.5 * curvature)
        assert abs(u[-3]) > abs(u_half)


def _tip_radial(curvature):
    kb, _, _ = blade_matrices(_geometry(curvature), n_nodes=10, young=210e9, density=7800.0)
    f = np.zeros(kb.shape[0])
    f[-2] = -1.0
    return np.linalg.solve(kb[3:, 3:], f[3:])[-3]


def test_straight_blade_has_no_radial_response():
    assert abs(_tip_radial(0.0)) < 1e-12 * abs(_tip_radial(1.0)) + 1e-20


def test_bad_nodal_diameter_is_refused():
    with pytest.raises(ValueError, match="retained nodal diameter"):
        nodal_diameter_modes(_casing(40), ks=[2], k=20)
    with pytest.raises(ValueError, match="nodal diameters must lie"):
        nodal_diameter_modes(_disk(), ks=[12], k=3)
