"""Stress recovery of the beam model (beam.structures: the fibre stresses E (eps +- c kappa))
against closed forms: a static tip load on a clamped blade (statics: the root carries the
load's moment) and an inextensional ring mode (kappa = (k^2 - 1) v / R^2, the thin ring)."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from beam import blade_matrices
from beam.structures import ring_stress, root_stress_rows
from meshing.geometry import BladedDisk

# Table 1 (docs/model.md 2)
E_B, H, W = 210e9, 0.01, 0.1
E_C, H_C, R_C = 70e9, 0.01, 0.4895


@pytest.mark.parametrize("curvature", [0.0, 1.0])
def test_a_tip_load_on_a_clamped_blade_gives_the_root_stress_of_statics(curvature):
    # Euler-Bernoulli cubic elements are exact for a point load at a node: the root's
    # moment is r x F (r from the root to the tip), its axial force F along the first
    # element; sigma = N / A +- M c / I
    disk = BladedDisk(n_blades=22, tip_radius=0.4795, blade_length=0.2, blade_thickness=H,
                      width=W, curvature=curvature, lean=0.2, hub_radius=0.1)
    k, _, nodes = blade_matrices(disk, n_nodes=10, young=E_B, density=7800.0)
    force = np.array([120.0, -350.0])  # N, at the tip, blade frame
    f = np.zeros(k.shape[0])
    f[-3:-1] = force
    u = np.zeros(k.shape[0])
    u[3:] = np.linalg.solve(k[3:, 3:], f[3:])  # root clamped
    sigma = root_stress_rows(nodes, young=E_B, thickness=H) @ u[:6]
    arm = nodes[-1] - nodes[0]
    moment = arm[0] * force[1] - arm[1] * force[0]
    axis = (nodes[1] - nodes[0]) / np.linalg.norm(nodes[1] - nodes[0])
    area, inertia = W * H, W * H**3 / 12
    axial = float(force @ axis) / area
    bending = abs(moment) * (H / 2) / inertia
    np.testing.assert_allclose(sorted(sigma), sorted([axial + bending, axial - bending]),
                               rtol=1e-8)
    assert bending > 1e6  # a real bending stress, not two zeros


def _ring_mode(n_el, k, amplitude):
    """Nodal dof (u, du/dxi, v, dv/dxi) of the inextensional mode v = A cos(k theta),
    u = -(A / k) sin(k theta) (du/dtheta = -v: no membrane strain)."""
    th = 2 * np.pi * np.arange(n_el) / n_el
    v = amplitude * np.cos(k * th)
    dv = -k * amplitude * np.sin(k * th) / R_C
    u = -(amplitude / k) * np.sin(k * th)
    du = -amplitude * np.cos(k * th) / R_C
    return np.stack([u, du, v, dv], axis=1).ravel(), th


@pytest.mark.parametrize("k", [2, 4])
def test_an_inextensional_ring_mode_gives_the_thin_ring_bending_stress(k):
    # sigma = +- E c (k^2 - 1) A cos(k theta) / R^2 (no membrane stress); the nodal curvature
    # of the cubic elements, averaged over the two at a node, converges at second order (on
    # the paper's 40 elements: 1.1% high at k = 2, 3.4% at k = 4)
    amplitude = 0.01  # m
    errors = []
    for n_el in (40, 80, 160):
        dof, th = _ring_mode(n_el, k, amplitude)
        sigma = ring_stress(R_C, 2 * np.pi / n_el, n_el, young=E_C, thickness=H_C) @ dof
        exact = E_C * (H_C / 2) * (k**2 - 1) * amplitude * np.cos(k * th) / R_C**2
        np.testing.assert_allclose(sigma[0::2], -sigma[1::2], atol=1e-9 * abs(exact).max())
        errors.append(np.abs(np.abs(sigma[0::2]) - np.abs(exact)).max() / abs(exact).max())
    assert errors[0] < 0.04
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 1.9), (errors, rates)


def test_a_ring_stretched_uniformly_carries_the_hoop_stress():
    # v = A everywhere, u = 0: eps = A / R, kappa = -(d2v) = 0 -> sigma = E A / R on both
    # fibres (the hoop strain of a uniformly expanded ring)
    n_el, amplitude = 40, 1e-4
    dof = np.zeros(4 * n_el)
    dof[2::4] = amplitude
    sigma = ring_stress(R_C, 2 * np.pi / n_el, n_el, young=E_C, thickness=H_C) @ dof
    np.testing.assert_allclose(sigma, E_C * amplitude / R_C, rtol=1e-12)


def test_the_structures_carry_their_stress_operators():
    from beam import bladed_disk, ring
    from meshing.geometry import Casing

    disk = BladedDisk(n_blades=22, tip_radius=0.4795, blade_length=0.2, blade_thickness=H,
                      width=W, curvature=1.0, lean=0.2, hub_radius=0.1)
    d = bladed_disk(disk, n_nodes=10, young=E_B, density=7800.0, root_radial=1e9,
                    root_tangential=1.67e5, root_rotational=1.49e4, coupling=4.85e5)
    c = ring(Casing(radius=R_C, thickness=H_C, width=W), n_elements=40, young=E_C,
             density=2800.0)
    assert d.stress_op.shape == (44, d.ndof) and c.stress_op.shape == (80, c.ndof)
    np.testing.assert_allclose(d.stress_angles[::2], d.angles)
    np.testing.assert_allclose(c.stress_angles[::2], c.angles)
    # the same rows for every blade (the sectors' dof are alike) and a static solve of the
    # whole disk under one tip load loads that blade's root most
    f = np.zeros(d.ndof)
    f[d.tangential_op.indices[5]] = 100.0  # blade 5's tip, tangential
    u = spla.spsolve(d.stiffness.tocsc(), f)
    sigma = np.abs(d.stress_op @ u).reshape(22, 2).max(axis=1)
    assert int(np.argmax(sigma)) == 5


def test_the_ring_sections_turn_with_a_rigid_rotation_and_not_with_a_translation():
    # psi = u/R - dv/dxi (beam.structures): a rigid counter-clockwise rotation alpha
    # (u = R alpha, v = 0) turns every section by +alpha, as the blades' gamma and the 2D
    # model's rotation do; a rigid translation (v = a cos theta, u = -a sin theta) turns none
    from beam.structures import ring
    from meshing.geometry import Casing

    c = ring(Casing(radius=R_C, thickness=H_C, width=W), n_elements=40, young=E_C,
             density=2800.0)
    n, b, a = c.n_sectors, c.angles, 1e-3
    rotation = np.zeros(4 * n)
    rotation[0::4] = R_C * a
    np.testing.assert_allclose(c.rotation_op @ rotation, a, rtol=1e-12)
    shift = np.zeros(4 * n)
    shift[0::4], shift[1::4] = -a * np.sin(b), -(a / R_C) * np.cos(b)
    shift[2::4], shift[3::4] = a * np.cos(b), -(a / R_C) * np.sin(b)
    assert np.abs(c.rotation_op @ shift).max() < 1e-15
