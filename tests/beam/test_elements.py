"""Element matrices: the straight cantilever blade and the free ring against closed forms."""

import numpy as np
import pytest
import scipy.linalg as la
from scipy.optimize import brentq

from beam import blade_matrices, frame_local, lowest_frequencies, ring, ring_element
from meshing.geometry import BladedDisk, Casing

# Table 1 (docs/model.md 2)
E_B, RHO_B, H, W = 210e9, 7800.0, 0.01, 0.1
E_C, RHO_C, R_C = 70e9, 2800.0, 0.4895
LENGTH = 0.2


def _straight_blade(n_nodes):
    disk = BladedDisk(n_blades=22, tip_radius=0.4795, blade_length=LENGTH, blade_thickness=H,
                      width=W, curvature=0.0, lean=0.2, hub_radius=0.1)
    k, m, _ = blade_matrices(disk, n_nodes=n_nodes, young=E_B, density=RHO_B)
    k, m = k[3:, 3:], m[3:, 3:]  # clamped root
    lam, vec = la.eigh(k, m)
    axial = np.abs(vec[0::3]).sum(axis=0) > np.abs(vec[1::3]).sum(axis=0)
    return np.sqrt(lam), axial


def _cantilever_roots():
    # roots of cos(x) cosh(x) = -1 (Euler-Bernoulli clamped-free beam)
    f = lambda x: np.cos(x) * np.cosh(x) + 1.0  # noqa: E731
    return np.array([brentq(f, a, b) for a, b in [(1, 3), (4, 5), (7, 8.5)]])


def _bending_reference():
    a, i = H * W, W * H**3 / 12
    return _cantilever_roots() ** 2 * np.sqrt(E_B * i / (RHO_B * a * LENGTH**4))


AXIAL_REFERENCE = np.pi / (2 * LENGTH) * np.sqrt(E_B / RHO_B)  # clamped-free rod


def test_cantilever_roots_match_the_textbook_values():
    # beta_n L = 1.8751, 4.6941, 7.8548 (the cantilever's eigenvalues, any vibration textbook)
    np.testing.assert_allclose(_cantilever_roots(), [1.8751, 4.6941, 7.8548], atol=1e-4)


def test_frame_element_rigid_motions_cost_nothing():
    k, m = frame_local(length=0.3, young=E_B, area=H * W, inertia=W * H**3 / 12,
                       density=RHO_B)
    translation_y = np.array([0, 1, 0, 0, 1, 0.0])
    rotation = np.array([0, 0, 1, 0, 0.3, 1.0])  # small rotation about node 1
    for r in (translation_y, rotation):
        assert np.abs(k @ r).max() < 1e-6 * np.abs(k).max()
    # the mass of a translation is the element's mass rho A l
    assert translation_y @ m @ translation_y == pytest.approx(RHO_B * H * W * 0.3, rel=1e-12)


def test_straight_cantilever_at_ten_nodes_matches_euler_bernoulli():
    omega, axial = _straight_blade(10)
    bending = omega[~axial][:3]
    np.testing.assert_allclose(bending, _bending_reference(), rtol=1e-3)
    # linear rod elements with consistent mass over-estimate by ~ (kh)^2/24 = 0.13% here
    assert omega[axial][0] == pytest.approx(AXIAL_REFERENCE, rel=2e-3)
    assert omega[axial][0] > AXIAL_REFERENCE


def _slope(h, err):
    return np.polyfit(np.log(h), np.log(err), 1)[0]


def test_cantilever_convergence_rates():
    nels = np.array([4, 8, 16, 32])
    errs_b, errs_a = [], []
    for nel in nels:
        omega, axial = _straight_blade(nel + 1)
        errs_b.append(np.abs(omega[~axial][:3] / _bending_reference() - 1))
        errs_a.append(abs(omega[axial][0] / AXIAL_REFERENCE - 1))
    errs_b = np.array(errs_b)
    h = 1.0 / nels
    # cubic Hermite: eigenvalue error O(h^4); linear rod: O(h^2)
    for n in range(3):
        assert _slope(h, errs_b[:, n]) == pytest.approx(4.0, abs=0.3)
    assert _slope(h, np.array(errs_a)) == pytest.approx(2.0, abs=0.1)


def _thin_ring(k):
    # docs/model.md 2: inextensional ring, omega_k = sqrt(EI/(rho A R^4)) k (k^2-1)/sqrt(k^2+1)
    a, i = H * W, W * H**3 / 12
    return np.sqrt(E_C * i / (RHO_C * a * R_C**4)) * k * (k**2 - 1) / np.sqrt(k**2 + 1)


def _extensible_ring(k):
    # exact continuum of the same energy: u = U sin k theta, v = V cos k theta, both strains
    # ~ cos k theta: eps = (kU + V)/R, kappa = (kU + k^2 V)/R^2, mass rho A (U^2 + V^2)
    a, i = H * W, W * H**3 / 12
    g1, g2 = np.array([k, 1.0]), np.array([k, k**2])
    kk = E_C * a / R_C**2 * np.outer(g1, g1) + E_C * i / R_C**4 * np.outer(g2, g2)
    return np.sqrt(la.eigh(kk, RHO_C * a * np.eye(2), eigvals_only=True)[0])


def _ring(nel):
    return ring(Casing(radius=R_C, thickness=H, width=W), n_elements=nel, young=E_C,
                density=RHO_C)


def test_free_ring_at_forty_elements_matches_the_thin_ring_formula():
    ks = np.arange(2, 7)
    omega = lowest_frequencies(_ring(40), ks)
    np.testing.assert_allclose(omega, _thin_ring(ks), rtol=5e-3)


def test_free_ring_rigid_motions():
    c = _ring(40)
    # k = 0: the rigid rotation is exact; k = 1: the translation (v = cos, u = -sin) is
    # only approximated by the cubics, a near-zero frequency
    omega = lowest_frequencies(c, [0, 1])
    assert omega[0] < 1e-6 * _thin_ring(2)
    assert omega[1] < 2e-3 * _thin_ring(2)
    ke, _ = ring_element(radius=R_C, angle=0.3, young=E_C, area=H * W, inertia=W * H**3 / 12,
                         density=RHO_C)
    # rigid rotation of an element: u = 1 at both nodes, no slope, v = 0
    rot = np.array([1.0, 0, 0, 0, 1.0, 0, 0, 0])
    assert rot @ ke @ rot < 1e-12 * np.trace(ke)


def test_free_ring_convergence_rate():
    ks = np.arange(2, 7)
    nels = np.array([32, 64, 128])
    exact = np.array([_extensible_ring(k) for k in ks])
    errs = np.array([np.abs(lowest_frequencies(_ring(n), ks) / exact - 1) for n in nels])
    slopes = np.array([_slope(1.0 / nels, errs[:, j]) for j in range(ks.size)])
    # cubic Hermite: O(h^4) asymptotically; the membrane-locking part of the error (u' is
    # quadratic where v / R is cubic) decays faster, so the fitted slopes over 32..128
    # elements lie between 4 and ~5.2 (measured 5.17 for k = 2 down to 4.22 for k = 6),
    # approaching 4 as k grows
    assert np.all((slopes > 3.9) & (slopes < 5.5))
    assert np.all(np.diff(slopes) < 0)
    # and the thin-ring formula is the inextensional limit of the same continuum: 0.01%
    np.testing.assert_allclose(exact, _thin_ring(ks), rtol=1e-4)
