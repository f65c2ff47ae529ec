"""Stress and rotation recovery of the plane-stress model at the mesh's boundary vertices.

For a displacement u of the mesh's nodes (dof 2 i + c, the order of ``fem.assemble``):

    eps = sym grad u,   sigma = E / (1 - nu^2) [[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]]
                                 (eps_xx, eps_yy, gamma_xy),
    omega = 1/2 (du_y/dx - du_x/dy)   (the infinitesimal rotation, rad).

Each element gives its own value at its corners (the isoparametric gradient of its P1 or P2
shape functions there: a straight-sided P2 element's strain is linear, and nearly so in a
curved one, so its extremes are at the corners);
a vertex takes the mean of the elements that meet at it (the usual nodal averaging). The
points are the vertices on the mesh's boundary: the free faces, the clamped hub, the blade
roots' corners, where a structure in bending carries its largest stress (docs/model.md 3.5).

The rows are linear operators of the dof vector (scipy CSR), so that ``rom`` projects them onto
a basis as it does the interface rows; the plane-stress von Mises stress of a point is
sqrt(s_xx^2 - s_xx s_yy + s_yy^2 + 3 s_xy^2) of its three rows (``contact.kernel``).
Pure numpy: no dolfinx.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

__all__ = ["Recovery", "boundary_vertices", "recovery", "von_mises"]

# reference coordinates (xi, eta) of a triangle's corners
_CORNERS = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


@dataclass(frozen=True)
class Recovery:
    """Stress and rotation rows at a mesh's recovery points.

    nodes : (P,) the vertices (mesh node indices); stress : (3 P, ndof) Pa per unit dof,
    rows (s_xx, s_yy, s_xy) point by point; rotation : (P, ndof) rad per unit dof.
    """

    nodes: np.ndarray
    stress: sp.csr_matrix
    rotation: sp.csr_matrix


def _reference_gradients(order: int) -> np.ndarray:
    """(3 corners, nodes per cell, 2) d/dxi, d/deta of the shape functions (gmsh order: the
    corners, then the mid-points of edges 0-1, 1-2, 2-0) at the corners."""
    xi, eta = _CORNERS[:, 0], _CORNERS[:, 1]
    l0, l1, l2 = 1 - xi - eta, xi, eta
    # d(l0, l1, l2)/d(xi, eta)
    dl = np.array([[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]])
    if order == 1:
        return np.broadcast_to(dl, (3, 3, 2)).copy()
    lam = np.stack([l0, l1, l2], axis=1)  # (corner, 3)
    g = np.empty((3, 6, 2))
    for i in range(3):  # corners: l_i (2 l_i - 1)
        g[:, i] = (4 * lam[:, i] - 1)[:, None] * dl[i]
    for n, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):  # mid-points: 4 l_i l_j
        g[:, 3 + n] = 4 * (lam[:, j, None] * dl[i] + lam[:, i, None] * dl[j])
    return g


def boundary_vertices(cells: np.ndarray) -> np.ndarray:
    """(P,) sorted corner nodes on the mesh's boundary (on an edge of a single cell)."""
    c = cells[:, :3]
    edges = np.sort(np.concatenate([c[:, [0, 1]], c[:, [1, 2]], c[:, [2, 0]]]), axis=1)
    unique, count = np.unique(edges, axis=0, return_counts=True)
    return np.unique(unique[count == 1])


def recovery(points: np.ndarray, cells: np.ndarray, *, young: float, poisson: float,
             nodes: np.ndarray | None = None) -> Recovery:
    """The stress and rotation rows at ``nodes`` (default: :func:`boundary_vertices`).

    points : (n, 2) m; cells : (c, 3) or (c, 6) triangles, gmsh node order, isoparametric;
    young (Pa), poisson (-): the plane-stress material.
    """
    order = 1 if cells.shape[1] == 3 else 2
    nodes = boundary_vertices(cells) if nodes is None else np.asarray(nodes, dtype=np.int64)
    n_nodes, ndof = points.shape[0], 2 * points.shape[0]
    slot = np.full(n_nodes, -1)
    slot[nodes] = np.arange(nodes.size)
    cell_idx, corner = np.nonzero(slot[cells[:, :3]] >= 0)  # each (cell, corner) at a point
    if not cell_idx.size:
        raise ValueError("no recovery point is a corner of the mesh")
    ref = _reference_gradients(order)[corner]  # (e, v, 2)
    x = points[cells[cell_idx]]  # (e, v, 2)
    jac = np.einsum("evi,evj->eij", x, ref)  # J_ij = sum_v x_v,i dN_v/dxi_j
    det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
    # either orientation (gmsh's cells may turn either way); a degenerate corner is an error
    if not np.all(np.abs(det) > 1e-12 * np.abs(x).max() ** 2):
        raise ValueError("an element has a degenerate Jacobian at a corner")
    inv = np.stack([np.stack([jac[:, 1, 1], -jac[:, 0, 1]], -1),
                    np.stack([-jac[:, 1, 0], jac[:, 0, 0]], -1)], 1) / det[:, None, None]
    grad = np.einsum("evj,eji->evi", ref, inv)  # dN_v/dx_i = dN_v/dxi_j (J^-1)_ji
    dx, dy = grad[..., 0], grad[..., 1]  # (e, v)
    zero = np.zeros_like(dx)
    # (e, component, v, c): the element's value from dof (node v, component c)
    exx = np.stack([dx, zero], -1)
    eyy = np.stack([zero, dy], -1)
    gxy = np.stack([dy, dx], -1)
    e, nu = young, poisson
    scale = e / (1 - nu**2)
    sxx, syy = scale * (exx + nu * eyy), scale * (eyy + nu * exx)
    sxy = e / (2 * (1 + nu)) * gxy
    rot = 0.5 * np.stack([-dy, dx], -1)
    point = slot[cells[cell_idx, corner]]
    share = 1.0 / np.bincount(point, minlength=nodes.size)[point]  # the mean over elements
    cols = (2 * cells[cell_idx][:, :, None] + np.arange(2)).reshape(len(cell_idx), -1)

    def rows(values: list[np.ndarray]) -> sp.csr_matrix:
        c = len(values)
        data = np.stack([v.reshape(len(cell_idx), -1) for v in values], 1) * share[:, None,
                                                                                    None]
        r = (c * point[:, None] + np.arange(c))[:, :, None]
        r = np.broadcast_to(r, data.shape)
        col = np.broadcast_to(cols[:, None, :], data.shape)
        out = sp.csr_matrix((data.ravel(), (r.ravel(), col.ravel())),
                            shape=(c * nodes.size, ndof))
        out.sum_duplicates()
        return out

    return Recovery(nodes=nodes, stress=rows([sxx, syy, sxy]), rotation=rows([rot]))


def von_mises(stress: np.ndarray) -> np.ndarray:
    """(..., P) plane-stress von Mises stress of (..., 3 P) rows (s_xx, s_yy, s_xy) point by
    point."""
    s = np.asarray(stress).reshape(*np.shape(stress)[:-1], -1, 3)
    sxx, syy, sxy = s[..., 0], s[..., 1], s[..., 2]
    return np.sqrt(sxx**2 - sxx * syy + syy**2 + 3 * sxy**2)
