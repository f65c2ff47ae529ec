"""Every dolfinx call whose spelling differs between dolfinx 0.5 (Debian 12) and 0.9 (Debian 13).

Nothing else in ``fem/`` looks at the dolfinx version. Differences handled here:
- the coordinate element of a mesh: ``ufl.VectorElement`` (0.5) or ``basix.ufl.element`` (>= 0.7);
- the vector Lagrange space: ``VectorFunctionSpace`` (0.5) or ``functionspace`` with a shape
  (>= 0.7);
- the gmsh -> dolfinx node permutation: ``dolfinx.io.gmshio.cell_perm_array`` (0.5 - 0.9),
  ``dolfinx.io.gmsh`` (>= 0.10), or ``dolfinx.cpp.io.perm_gmsh`` (builds without gmshio).
"""

from __future__ import annotations

import dolfinx
import dolfinx.fem
import dolfinx.fem.petsc
import dolfinx.mesh
import numpy as np
import ufl
from mpi4py import MPI

__all__ = ["VERSION", "create_mesh", "vector_space", "assemble_petsc_matrix", "constant"]

VERSION = tuple(int(p) for p in dolfinx.__version__.split(".")[:2])


def _gmsh_permutation(n_nodes: int) -> np.ndarray:
    """Column order that turns gmsh triangle nodes into dolfinx's."""
    cell = dolfinx.mesh.CellType.triangle
    try:
        from dolfinx.io import gmshio as io_gmsh  # 0.5 - 0.9
    except ImportError:
        try:
            from dolfinx.io import gmsh as io_gmsh  # >= 0.10
        except ImportError:
            io_gmsh = None
    if io_gmsh is not None and hasattr(io_gmsh, "cell_perm_array"):
        return np.asarray(io_gmsh.cell_perm_array(cell, n_nodes))
    return np.asarray(dolfinx.cpp.io.perm_gmsh(cell, n_nodes))


def create_mesh(points: np.ndarray, cells: np.ndarray, order: int):
    """A serial dolfinx mesh from gmsh-ordered triangles.

    points : (n, 2) coordinates; cells : (c, 3) or (c, 6) node indices in gmsh order;
    order : the coordinate element's degree (1 or 2).
    """
    cells = np.ascontiguousarray(cells[:, _gmsh_permutation(cells.shape[1])], dtype=np.int64)
    points = np.ascontiguousarray(points, dtype=np.float64)
    if VERSION < (0, 7):
        domain = ufl.Mesh(ufl.VectorElement("Lagrange", ufl.triangle, order))
    else:
        import basix.ufl
        domain = ufl.Mesh(basix.ufl.element("Lagrange", "triangle", order, shape=(2,)))
    return dolfinx.mesh.create_mesh(MPI.COMM_SELF, cells, points, domain)


def vector_space(mesh, degree: int):
    """The (2,)-valued Lagrange space of the given degree."""
    if VERSION < (0, 7):
        return dolfinx.fem.VectorFunctionSpace(mesh, ("Lagrange", degree))
    return dolfinx.fem.functionspace(mesh, ("Lagrange", degree, (2,)))


def constant(mesh, value: float):
    """A mesh constant (changing its value does not recompile the form)."""
    from petsc4py import PETSc
    return dolfinx.fem.Constant(mesh, PETSc.ScalarType(value))


def assemble_petsc_matrix(form):
    """Assemble a bilinear form (no boundary conditions) into an assembled PETSc matrix."""
    mat = dolfinx.fem.petsc.assemble_matrix(dolfinx.fem.form(form))
    mat.assemble()
    return mat
