"""Real-cyclic reduction of a sector to one nodal diameter, and expansion to the full structure.

docs/model.md 3.2. The structure is N copies of a sector turned by multiples of a = 2 pi / N. In
sector n the dof values, expressed in the frame turned by n a, are (the cosine and sine copies
of the k-nodal-diameter pair, n = 0 .. N-1)

    u_n^1 = x_c cos(n k a) - x_s sin(n k a),     u_n^2 = x_s cos(n k a) + x_c sin(n k a).

The right cut of sector n is the left cut of sector n + 1; with Q(a) the rotation of the
Cartesian dof pairs of a node, continuity of mode 1 and mode 2 ties the sector's right cut to
its left cut:

    x_c,R = Q(a) (cos(k a) x_c,L - sin(k a) x_s,L),
    x_s,R = Q(a) (cos(k a) x_s,L + sin(k a) x_c,L).

The independent unknowns z = [z_c, z_s] are the interior and left-cut dofs (minus the clamped
ones) of the two copies; T maps them to [x_c, x_s], and K_k = T^T diag(K, K) T,
M_k = T^T diag(M, M) T. Every eigenvalue of (K_k, M_k) is double: z = [z_c, z_s] and
[-z_s, z_c] are the two members of the pair.

Dof layout everywhere: 2 i + c for node i, Cartesian component c (x, y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

__all__ = ["CyclicReduction", "SectorLayout", "cyclic_transformation", "expand_pair",
           "full_matrix", "reduce", "rotation_blocks", "sector_layout"]


@dataclass(frozen=True)
class SectorLayout:
    """Which sector nodes are independent.

    n_nodes : nodes of the sector mesh.
    left, right : (m,) paired cut nodes, right[i] = Q(a) left[i].
    fixed : (f,) clamped nodes (zero displacement).
    angle : a, the sector angle (rad).
    """

    n_nodes: int
    left: np.ndarray
    right: np.ndarray
    fixed: np.ndarray
    angle: float

    @property
    def independent_nodes(self) -> np.ndarray:
        """Nodes that carry unknowns: not on the right cut, not clamped (sorted)."""
        mask = np.ones(self.n_nodes, bool)
        mask[self.right] = False
        mask[self.fixed] = False
        return np.flatnonzero(mask)

    @property
    def owned_nodes(self) -> np.ndarray:
        """Nodes a sector contributes to the full mesh: all but the right cut (sorted)."""
        mask = np.ones(self.n_nodes, bool)
        mask[self.right] = False
        return np.flatnonzero(mask)


def sector_layout(n_nodes: int, left, right, fixed, angle: float) -> SectorLayout:
    left, right = np.asarray(left, int), np.asarray(right, int)
    if left.shape != right.shape:
        raise ValueError("left and right cuts must have the same number of nodes")
    return SectorLayout(n_nodes, left, right, np.asarray(fixed, int), float(angle))


def rotation_blocks(n_nodes: int, angle: float) -> sp.csr_matrix:
    """(2 n, 2 n) block-diagonal rotation of every node's Cartesian pair by ``angle``."""
    c, s = np.cos(angle), np.sin(angle)
    i = np.arange(n_nodes)
    rows = np.concatenate([2 * i, 2 * i, 2 * i + 1, 2 * i + 1])
    cols = np.concatenate([2 * i, 2 * i + 1, 2 * i, 2 * i + 1])
    vals = np.repeat([c, -s, s, c], n_nodes)
    return sp.csr_matrix((vals, (rows, cols)), shape=(2 * n_nodes, 2 * n_nodes))


def cyclic_transformation(layout: SectorLayout, k: int) -> sp.csr_matrix:
    """T: (4 n, 2 p) sparse, z = [z_c, z_s] (p independent dofs each) -> [x_c, x_s] (2 n each)."""
    ka = k * layout.angle
    return _transformation(layout, np.cos(ka), np.sin(ka))


def _transformation(layout: SectorLayout, cka: float, ska: float) -> sp.csr_matrix:
    """T for given cos(k a), sin(k a) (T is affine in them)."""
    n = layout.n_nodes
    ind = layout.independent_nodes
    col_of = np.full(n, -1)
    col_of[ind] = np.arange(len(ind))
    p = 2 * len(ind)
    rows, cols, vals = [], [], []
    # independent dofs: identity in both copies
    dofs = (2 * ind[:, None] + np.arange(2)).ravel()
    cidx = (2 * col_of[ind][:, None] + np.arange(2)).ravel()
    for copy in (0, 1):
        rows.append(copy * 2 * n + dofs)
        cols.append(copy * p + cidx)
        vals.append(np.ones(len(dofs)))
    # right cut: Q(a) (cos ka x_L - sin ka x_L') with (c, s) copies
    free = col_of[layout.left] >= 0
    lft, rgt = layout.left[free], layout.right[free]
    q = np.array([[np.cos(layout.angle), -np.sin(layout.angle)],
                  [np.sin(layout.angle), np.cos(layout.angle)]])
    for i in range(2):  # component of the right-cut dof
        for j in range(2):  # component of the left-cut dof
            r = 2 * rgt + i
            cl = 2 * col_of[lft] + j
            # x_c,R = Q (cka zc_L - ska zs_L);  x_s,R = Q (cka zs_L + ska zc_L)
            for copy_row, copy_col, factor in ((0, 0, cka), (0, 1, -ska), (1, 1, cka),
                                               (1, 0, ska)):
                rows.append(copy_row * 2 * n + r)
                cols.append(copy_col * p + cl)
                vals.append(np.full(len(r), q[i, j] * factor))
    rows, cols, vals = map(np.concatenate, (rows, cols, vals))
    keep = vals != 0.0
    return sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(4 * n, 2 * p))


def reduce(K: sp.spmatrix, M: sp.spmatrix, T: sp.spmatrix) -> tuple[sp.csr_matrix,
                                                                     sp.csr_matrix]:
    """K_k = T^T diag(K, K) T and M_k likewise (symmetric, (2 p, 2 p))."""
    Kd, Md = sp.block_diag((K, K), format="csr"), sp.block_diag((M, M), format="csr")
    Kk, Mk = (T.T @ Kd @ T).tocsr(), (T.T @ Md @ T).tocsr()
    return ((Kk + Kk.T) * 0.5).tocsr(), ((Mk + Mk.T) * 0.5).tocsr()


class CyclicReduction:
    """(K_k, M_k) for any k from six k-independent matrices, computed once per sector.

    T(k) = T_0 + cos(k a) T_c + sin(k a) T_s, hence with D = diag(A, A)
    T^T D T = A_00 + c (A_0c + A_c0) + s (A_0s + A_s0) + c^2 A_cc + s^2 A_ss + c s (A_cs + A_sc),
    A_xy = T_x^T D T_y. All terms share one sparsity pattern, so each k costs a weighted sum of
    value arrays. Equal to :func:`reduce` with :func:`cyclic_transformation` (tested).
    """

    def __init__(self, layout: SectorLayout, K: sp.spmatrix, M: sp.spmatrix):
        self.layout = layout
        t0 = _transformation(layout, 0.0, 0.0)
        tc = (_transformation(layout, 1.0, 0.0) - t0).tocsr()
        ts = (_transformation(layout, 0.0, 1.0) - t0).tocsr()
        self._terms = {}
        for name, A in (("K", K), ("M", M)):
            D = sp.block_diag((A, A), format="csr")
            prod = lambda x, y, D=D: (x.T @ D @ y).tocsr()  # noqa: E731
            terms = [prod(t0, t0), prod(t0, tc) + prod(tc, t0), prod(t0, ts) + prod(ts, t0),
                     prod(tc, tc), prod(ts, ts), prod(tc, ts) + prod(ts, tc)]
            pattern = abs(terms[0])
            for t in terms[1:]:
                pattern = pattern + abs(t)
            pattern.data[:] = 1.0
            pattern.sort_indices()
            # each term's values at the pattern's entries (explicit zeros where it has none)
            rows = np.repeat(np.arange(pattern.shape[0]), np.diff(pattern.indptr))
            data = [np.asarray(t[rows, pattern.indices]).ravel() for t in terms]
            self._terms[name] = (pattern.indptr, pattern.indices, np.array(data), pattern.shape)

    def matrices(self, k: int) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """(K_k, M_k), (2 p, 2 p) CSR with sorted indices."""
        c, s = np.cos(k * self.layout.angle), np.sin(k * self.layout.angle)
        w = np.array([1.0, c, s, c * c, s * s, c * s])
        out = []
        for name in ("K", "M"):
            indptr, indices, data, shape = self._terms[name]
            A = sp.csr_matrix((w @ data, indices, indptr), shape=shape)
            out.append(A)
        return out[0], out[1]


def expand_pair(layout: SectorLayout, n_sectors: int, k: int, T: sp.spmatrix,
                z: np.ndarray) -> np.ndarray:
    """The pair on the full mesh from one eigenvector z of (K_k, M_k).

    The full mesh is numbered as :func:`meshing.mesh.full_mesh` does: sector n owns the nodes
    n * m + j, j over the sector's owned nodes (all but its right cut), in order.

    Returns
    -------
    (2 N m, 2): column 0 from (x_c, x_s), column 1 from (-x_s, x_c) (mode 1 turned by a
    quarter wavelength, pi / (2 k)), scaled so that each is mass-normalised on the full
    structure when z is M_k-normalised (factor sqrt(2 / N), valid for 0 < 2 k < N).
    """
    n = layout.n_nodes
    x = T @ z
    xc, xs = x[:2 * n].reshape(-1, 2), x[2 * n:].reshape(-1, 2)
    own = layout.owned_nodes
    out = np.empty((n_sectors, len(own), 2, 2))
    for s in range(n_sectors):
        c, si = np.cos(s * k * layout.angle), np.sin(s * k * layout.angle)
        u1 = xc[own] * c - xs[own] * si
        u2 = xs[own] * c + xc[own] * si
        q = np.array([[np.cos(s * layout.angle), -np.sin(s * layout.angle)],
                      [np.sin(s * layout.angle), np.cos(s * layout.angle)]])
        out[s, :, :, 0] = u1 @ q.T
        out[s, :, :, 1] = u2 @ q.T
    return out.reshape(-1, 2) * np.sqrt(2.0 / n_sectors)


def full_matrix(layout: SectorLayout, n_sectors: int, A: sp.spmatrix) -> sp.csr_matrix:
    """Assemble a sector matrix over the full mesh (rotated copies, cut dofs shared).

    A is the sector's (2 n, 2 n) matrix of an isotropic operator (so that the copy of sector
    s is Q(s a) A Q(s a)^T in the global frame). Node numbering as in :func:`expand_pair`.
    """
    n = layout.n_nodes
    own = layout.owned_nodes
    m = len(own)
    local = np.full(n, -1)
    local[own] = np.arange(m)
    partner = np.full(n, -1)
    partner[layout.right] = layout.left
    A = sp.csr_matrix(A)
    rows, cols, vals = [], [], []
    for s in range(n_sectors):
        gl = s * m + local
        on_r = layout.right
        gl[on_r] = ((s + 1) % n_sectors) * m + local[partner[on_r]]
        dof = (2 * gl[:, None] + np.arange(2)).ravel()
        Q = rotation_blocks(n, s * layout.angle)
        B = (Q @ A @ Q.T).tocoo()
        rows.append(dof[B.row])
        cols.append(dof[B.col])
        vals.append(B.data)
    size = 2 * n_sectors * m
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(size, size))


def single(layout: SectorLayout, n_sectors: int, k: int) -> bool:
    """True where the k-nodal-diameter modes are single (k = 0 and k = N/2): their cosine
    and sine copies decouple into two equal problems and the cosine copy alone is kept."""
    return k == 0 or 2 * k == n_sectors


def reduced_columns(layout: SectorLayout, n_sectors: int, k: int) -> np.ndarray:
    """Columns of (K_k, M_k) kept for nodal diameter k: all (the cosine and sine copies), or
    the cosine copy's where the modes are single (:func:`single`)."""
    q = 2 * len(layout.independent_nodes)
    return np.arange(q if single(layout, n_sectors, k) else 2 * q)


def expansion(layout: SectorLayout, n_sectors: int, k: int) -> sp.csr_matrix:
    """E_k: (2 N m, c) sparse, reduced unknowns z (:func:`reduced_columns`) -> the full-mesh
    displacement u_n^1 of :func:`expand_pair` (mode 1 form, no normalisation).

    Its columns span the whole k-nodal-diameter subspace of the full mesh (mode 2 of z is
    mode 1 of [-z_s, z_c]); E_k^T A_full E_k = c_k A_k for the sector matrices' reduction
    A_k, with c_k = N / 2 (0 < 2 k < N) or N (single modes). Node numbering as in
    :func:`expand_pair`.
    """
    n = layout.n_nodes
    T = cyclic_transformation(layout, k)[:, reduced_columns(layout, n_sectors, k)]
    Tc, Ts = T[:2 * n].tocsr(), T[2 * n:].tocsr()
    own = layout.owned_nodes
    own_dofs = (2 * own[:, None] + np.arange(2)).ravel()
    Tc, Ts = Tc[own_dofs], Ts[own_dofs]
    m = len(own)
    blocks = []
    for s in range(n_sectors):
        c, si = np.cos(s * k * layout.angle), np.sin(s * k * layout.angle)
        Q = rotation_blocks(m, s * layout.angle)
        blocks.append(Q @ (c * Tc - si * Ts))
    return sp.vstack(blocks, format="csr")
