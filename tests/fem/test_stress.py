"""Stress and rotation recovery of the plane-stress model (fem.stress) against closed forms:
fields the elements represent exactly (linear, and quadratic on straight-sided P2 cells), a
rigid rotation, and the bending stress of a clamped strip under an end load (statics: the
section at x carries the moment F (L - x), sigma = M c / I; the elasticity solution of an
end-loaded cantilever has the same sigma_xx, Timoshenko & Goodier, Theory of Elasticity,
art. 21) with its rate under refinement."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from fem.stress import boundary_vertices, recovery, von_mises

E, NU = 70e9, 0.3  # Table 1's aluminium (docs/model.md 2)


def strip(length, height, nx, ny, order=2):
    """A structured mesh of the rectangle [0, L] x [-h/2, h/2]: 2 nx ny triangles, gmsh node
    order (corners counter-clockwise, then the mid-points of edges 0-1, 1-2, 2-0)."""
    s = 2 if order == 2 else 1
    gx, gy = np.meshgrid(np.linspace(0, length, s * nx + 1),
                         np.linspace(-height / 2, height / 2, s * ny + 1), indexing="ij")
    points = np.stack([gx.ravel(), gy.ravel()], 1)
    node = lambda i, j: i * (s * ny + 1) + j  # noqa: E731
    cells = []
    for i in range(nx):
        for j in range(ny):
            a, b = (s * i, s * j), (s * i + s, s * j)
            c, d = (s * i + s, s * j + s), (s * i, s * j + s)
            for tri in ((a, b, c), (a, c, d)):
                corners = [node(*p) for p in tri]
                if order == 2:
                    mids = [node((p[0] + q[0]) // 2, (p[1] + q[1]) // 2)
                            for p, q in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0]))]
                    corners += mids
                cells.append(corners)
    return points, np.array(cells)


@pytest.mark.parametrize("order", [1, 2])
def test_a_linear_field_gives_its_constant_stress_and_rotation(order):
    points, cells = strip(0.3, 0.02, 6, 2, order)
    r = recovery(points, cells, young=E, poisson=NU)
    a = np.array([[1e-3, 2e-3], [-5e-4, 3e-4]])  # du_i/dx_j
    u = (points @ a.T).ravel()
    s = (r.stress @ u).reshape(-1, 3)
    exx, eyy, gxy = a[0, 0], a[1, 1], a[0, 1] + a[1, 0]
    expect = [E / (1 - NU**2) * (exx + NU * eyy), E / (1 - NU**2) * (eyy + NU * exx),
              E / (2 * (1 + NU)) * gxy]
    np.testing.assert_allclose(s, np.broadcast_to(expect, s.shape), rtol=1e-10)
    np.testing.assert_allclose(r.rotation @ u, 0.5 * (a[1, 0] - a[0, 1]), rtol=1e-10)


def test_a_quadratic_field_is_exact_at_every_boundary_vertex_of_p2_cells():
    points, cells = strip(0.3, 0.02, 5, 2)
    r = recovery(points, cells, young=E, poisson=NU)
    x, y = points[:, 0], points[:, 1]
    u = np.stack([1e-3 * (x**2 - y**2), 1e-3 * x * y], 1).ravel()
    xn, yn = x[r.nodes], y[r.nodes]
    exx, eyy, gxy = 2e-3 * xn, 1e-3 * xn, 1e-3 * (-2 * yn + yn)
    s = (r.stress @ u).reshape(-1, 3)
    scale = E / (1 - NU**2)
    np.testing.assert_allclose(s[:, 0], scale * (exx + NU * eyy), rtol=1e-9, atol=1e-3)
    np.testing.assert_allclose(s[:, 2], E / (2 * (1 + NU)) * gxy, rtol=1e-9, atol=1e-3)
    np.testing.assert_allclose(r.rotation @ u, 0.5 * 1e-3 * (yn + 2 * yn), atol=1e-15)


def test_a_rigid_rotation_carries_no_stress():
    points, cells = strip(0.3, 0.02, 6, 2)
    r = recovery(points, cells, young=E, poisson=NU)
    theta = 1e-3
    u = theta * np.stack([-points[:, 1], points[:, 0]], 1).ravel()
    assert np.abs(r.stress @ u).max() < 1e-9 * E * theta
    np.testing.assert_allclose(r.rotation @ u, theta, rtol=1e-12)


def test_boundary_vertices_are_the_rim_of_a_structured_strip():
    nx, ny = 6, 3
    points, cells = strip(0.3, 0.03, nx, ny)
    nodes = boundary_vertices(cells)
    x, y = points[nodes, 0], points[nodes, 1]
    on_rim = np.isclose(x, 0) | np.isclose(x, 0.3) | np.isclose(np.abs(y), 0.015)
    assert on_rim.all()
    assert nodes.size == 2 * (nx + ny)  # the corner nodes around the rim, counted once


def test_von_mises_of_uniaxial_pure_shear_and_equibiaxial_states():
    rows = np.array([[100.0, 0, 0, 0, 0, 50.0, -80.0, -80.0, 0]])
    np.testing.assert_allclose(von_mises(rows), [[100.0, np.sqrt(3) * 50.0, 80.0]])


def _cantilever_root_fibre(ny):
    """Mid-span top-fibre sigma_xx and its statics value for a P2 strip clamped at x = 0,
    with a uniform shear traction of resultant F at x = L."""
    pytest.importorskip("dolfinx")
    from fem.assemble import elasticity_matrices

    length, height, width, force = 0.2, 0.01, 0.1, 50.0
    points, cells = strip(length, height, 10 * ny, ny)
    k, _ = elasticity_matrices(points, cells, degree=2, young=E, poisson=NU, density=2800.0,
                               width=width)
    end = np.flatnonzero(np.isclose(points[:, 0], length))
    end = end[np.argsort(points[end, 1])]
    f = np.zeros(k.shape[0])
    le = height / ny  # consistent loads of a uniform traction on P2 edges: 1/6, 4/6, 1/6
    for e in range(ny):
        for n, share in zip(end[2 * e:2 * e + 3], (1 / 6, 4 / 6, 1 / 6), strict=True):
            f[2 * n + 1] += share * force / height * le
    free = np.flatnonzero(~np.repeat(np.isclose(points[:, 0], 0.0), 2))
    u = np.zeros(k.shape[0])
    u[free] = spla.spsolve(k[free][:, free].tocsc(), f[free])
    r = recovery(points, cells, young=E, poisson=NU)
    at = np.argmin(np.hypot(points[r.nodes, 0] - length / 2, points[r.nodes, 1] - height / 2))
    sxx = (r.stress @ u)[3 * at]
    inertia = width * height**3 / 12
    statics = -force * (length - points[r.nodes[at], 0]) * (height / 2) / inertia
    vm = von_mises(r.stress @ u)[at]
    return sxx, statics, vm


@pytest.mark.fem
def test_an_end_load_gives_the_bending_stress_of_statics_at_second_order():
    errors = []
    for ny in (2, 4):
        sxx, statics, vm = _cantilever_root_fibre(ny)
        assert abs(statics) > 1e6  # a real bending stress
        errors.append(abs(sxx / statics - 1))
        assert vm == pytest.approx(abs(sxx), rel=0.02)  # the surface is uniaxial
    assert errors[-1] < 0.005
    assert np.log2(errors[0] / errors[1]) > 1.5  # P2: the stress converges at second order
