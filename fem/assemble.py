"""Plane-stress elasticity of out-of-plane width w: stiffness and consistent mass.

    K: w * int sigma(u) : eps(v) dx,   M: w * rho * int u . v dx,
    sigma = lambda* tr(eps) I + 2 mu eps,  lambda* = E nu / (1 - nu^2),  mu = E / (2 (1 + nu))

(plane stress: lambda* is the 3D Lame constant with sigma_zz = 0 eliminated). The matrices are
returned as scipy CSR in the mesh's own node order, dof 2 i + c for node i, component c
(x, y), whatever order dolfinx chose internally.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import ufl
from scipy.spatial import cKDTree

from fem import compat

__all__ = ["elasticity_matrices"]


def _to_scipy(mat) -> sp.csr_matrix:
    indptr, indices, data = mat.getValuesCSR()
    return sp.csr_matrix((data.copy(), indices.copy(), indptr.copy()), shape=mat.getSize())


def elasticity_matrices(points: np.ndarray, cells: np.ndarray, *, degree: int, young: float,
                        poisson: float, density: float, width: float
                        ) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Stiffness K (N/m) and mass M (kg) of a plane-stress triangle mesh.

    Parameters
    ----------
    points : (n, 2) node coordinates (m).
    cells : (c, 3) or (c, 6) triangles, gmsh node order; the Lagrange degree ``degree`` must
        equal the geometric order (the dofs are then the mesh nodes).
    young (Pa), poisson (-), density (kg/m^3), width (m) : material and out-of-plane width.

    Returns
    -------
    K, M : (2 n, 2 n) CSR, dof 2 i + c.
    """
    order = 1 if cells.shape[1] == 3 else 2
    if degree != order:
        raise ValueError(f"Lagrange degree {degree} on a mesh of order {order}: they must match")
    mesh = compat.create_mesh(points, cells, order)
    V = compat.vector_space(mesh, degree)
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    E, nu = young, poisson
    lam = compat.constant(mesh, E * nu / (1 - nu**2))
    mu = compat.constant(mesh, E / (2 * (1 + nu)))
    w = compat.constant(mesh, width)
    rho_w = compat.constant(mesh, density * width)

    def eps(f):
        return ufl.sym(ufl.grad(f))

    def sigma(f):
        return lam * ufl.tr(eps(f)) * ufl.Identity(2) + 2 * mu * eps(f)

    K = _to_scipy(compat.assemble_petsc_matrix(w * ufl.inner(sigma(u), eps(v)) * ufl.dx))
    M = _to_scipy(compat.assemble_petsc_matrix(rho_w * ufl.inner(u, v) * ufl.dx))
    # dolfinx node -> mesh node, by coordinates
    xdof = V.tabulate_dof_coordinates()[:, :2]
    dist, node = cKDTree(points).query(xdof)
    if len(xdof) != len(points) or dist.max() > 1e-9 * np.abs(points).max():
        raise RuntimeError("dolfinx dofs do not coincide with the mesh nodes")
    new = (2 * node[:, None] + np.arange(2)).ravel()  # dolfinx dof 2 j + c -> 2 node[j] + c
    P = sp.csr_matrix((np.ones(len(new)), (new, np.arange(len(new)))), shape=K.shape)
    return (P @ K @ P.T).tocsr(), (P @ M @ P.T).tocsr()
