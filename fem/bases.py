"""Richer modal bases of a cyclic structure, one nodal diameter at a time on one sector.

The full structure's k-nodal-diameter subspace is the image of the sector's reduced unknowns
z under the expansion E_k (``fem.cyclic.expansion``), and E_k^T A E_k = c_k A_k for the
reduced matrices, so every basis below is computed on the sector's (K_k, M_k) and only
expanded at the end. Each k is solved alone, so every vector is a pure nodal diameter:

- :func:`diameter_modes`: the lowest ``count`` eigenmodes of each k (SLEPc), the structure's
  mode families (for 0 < 2 k < N each frequency is a pair: both members are kept);
- :func:`craig_bampton`: the static constraint modes K^-1 S^T of the interface rows S (the
  disk's blade-tip radial and tangential displacements, the casing's contact points),
  projected on each k: x_k = E_k K_k^-1 E_k^T S^T; plus, if asked, the fixed-interface modes
  (the interface nodes clamped) up to a frequency, and for a free structure its lowest
  eigenmodes (the rigid-body motions among them, which are then dropped); the span is
  diagonalised in (K_k, M_k) (a Ritz step). Its span holds K^-1 S^T, so the basis reproduces
  the static interface flexibility S K^-1 S^T of the structure (docs/fem.md, the bases).

Vectors are returned on the full mesh (numbering of ``meshing.mesh.full_mesh``),
mass-orthonormal with K-diagonal Ritz form, with their frequency and nodal diameter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fem.cyclic import CyclicReduction, expansion, reduced_columns, sector_layout, single
from fem.eigen import lowest_modes
from fem.modes import Material, sector_matrices

__all__ = ["CyclicBasis", "craig_bampton", "diameter_frequencies", "diameter_modes"]

# rad/s: below this a mode is a rigid-body motion of a free structure
_RIGID = 1.0
# relative singular value below which a constraint direction is dependent on the others
_RANK_TOL = 1e-10


@dataclass(frozen=True)
class CyclicBasis:
    """vectors : (ndof_full, m) mass-orthonormal; omega : (m,) rad/s ascending; nd : (m,)
    nodal diameter of each vector; seconds : wall time."""

    vectors: np.ndarray
    omega: np.ndarray
    nd: np.ndarray
    seconds: float = 0.0


class _Sector:
    """The sector's matrices and cyclic reduction, shared by every k."""

    def __init__(self, sector, material: Material, clamp: str | None, extra_fixed=()):
        self.sector, self.n = sector, sector.n_sectors
        self.K, self.M = sector_matrices(sector, material)
        fixed = sector.groups[clamp] if clamp else np.zeros(0, int)
        fixed = np.union1d(fixed, np.asarray(extra_fixed, int))
        self.layout = sector_layout(len(sector.points), sector.groups["left_cut"],
                                    sector.groups["right_cut"], fixed, sector.sector_angle)
        self.reduction = CyclicReduction(self.layout, self.K, self.M)
        self.free = clamp is None

    def matrices(self, k: int):
        cols = reduced_columns(self.layout, self.n, k)
        Kk, Mk = self.reduction.matrices(k)
        return Kk[cols][:, cols].tocsc(), Mk[cols][:, cols].tocsc()

    def scale(self, k: int) -> float:
        """c_k: E_k^T A E_k = c_k A_k."""
        return float(self.n if single(self.layout, self.n, k) else self.n / 2)

    def eigen(self, k: int, count: int, Kk, Mk):
        """The lowest ``count`` frequencies of (K_k, M_k) with their vectors (rigid-body ones
        included): count vectors for single modes, 2 count (both members of each pair)
        otherwise."""
        if single(self.layout, self.n, k) or not count:
            w2, z = lowest_modes(Kk, Mk, count=max(count, 1), shift=-1.0 if self.free else 0.0)
            return w2[:count], z[:, :count]
        # every eigenvalue is double: 2 count eigenpairs hold count pairs
        w2, z = lowest_modes(Kk, Mk, count=2 * count, shift=-1.0 if self.free else 0.0)
        return w2, z


def _expand(sec: _Sector, k: int, z: np.ndarray, E=None) -> np.ndarray:
    """Full-mesh vectors of reduced vectors z (columns), M-orthonormal if z is M_k-orthonormal
    (E: the expansion of k, if already formed)."""
    if E is None:
        E = expansion(sec.layout, sec.n, k)
    return (E @ z) / np.sqrt(sec.scale(k))


def _ritz(Kk, Mk, v: np.ndarray):
    """Eigenpairs of (K_k, M_k) in span(v): (omega, y) with y M_k-orthonormal. The columns
    are scaled to unit length first, so that the rank cut compares directions, not sizes."""
    v = v / np.linalg.norm(v, axis=0)
    u, sv, _ = np.linalg.svd(v, full_matrices=False)
    v = u[:, sv > _RANK_TOL * sv[0]]
    kr, mr = v.T @ (Kk @ v), v.T @ (Mk @ v)
    lam, c = sla.eigh(0.5 * (kr + kr.T), 0.5 * (mr + mr.T))
    return np.sqrt(np.clip(lam, 0.0, None)), v @ c


def _collect(parts, seconds) -> CyclicBasis:
    vectors = np.hstack([p[0] for p in parts])
    omega = np.concatenate([p[1] for p in parts])
    nd = np.concatenate([np.full(p[1].size, p[2]) for p in parts])
    order = np.argsort(omega, kind="stable")
    return CyclicBasis(vectors[:, order], omega[order], nd[order], seconds)


def _diameters(sec: _Sector, diameters) -> list[int]:
    ks = sorted(set(int(k) for k in diameters))
    if not ks or ks[0] < 0 or 2 * ks[-1] > sec.n:
        raise ValueError(f"nodal diameters must lie in 0 .. N/2 = {sec.n // 2}, got {ks}")
    return ks


def _diameter_eigen(sec: _Sector, diameters, count, max_frequency, progress):
    """(k, omega, z) for each nodal diameter: its lowest flexible frequencies and reduced
    vectors, ``count`` of them or every one up to ``max_frequency`` (diameter_modes)."""
    if (count is None) == (max_frequency is None):
        raise ValueError("give count or max_frequency")
    ks = _diameters(sec, diameters)
    for k in progress(ks) if progress else ks:
        Kk, Mk = sec.matrices(k)
        one = single(sec.layout, sec.n, k)
        rigid = 1 if sec.free and k <= 1 else 0  # frequencies: the turn, the shift pair
        want = count if count is not None else 4
        while True:
            n_eig = min(want + rigid, Kk.shape[0] // (1 if one else 2) - 2)
            w2, z = sec.eigen(k, n_eig, Kk, Mk)
            omega = np.sqrt(np.abs(w2))
            if count is not None or omega.max() > max_frequency or n_eig < want + rigid:
                break
            want *= 2
        keep = omega > _RIGID
        if count is not None:
            keep &= np.cumsum(keep) <= (count if one else 2 * count)
        else:
            keep &= omega <= max_frequency
        yield k, omega[keep], z[:, keep]


def diameter_modes(sector, *, material: Material, clamp: str | None, diameters,
                   count: int | None = None, max_frequency: float | None = None,
                   progress=None) -> CyclicBasis:
    """The lowest flexible modes of each nodal diameter (module docstring): ``count`` of
    them, or every one up to ``max_frequency`` rad/s.

    For 0 < 2 k < N each frequency is a pair and both members are returned (2 count
    vectors); for k = 0 and k = N/2, count vectors. A free structure's rigid-body modes
    (below 1 rad/s) are left out.
    """
    import time
    t0 = time.perf_counter()
    sec = _Sector(sector, material, clamp)
    parts = [(_expand(sec, k, z), omega, k)
             for k, omega, z in _diameter_eigen(sec, diameters, count, max_frequency, progress)]
    return _collect(parts, time.perf_counter() - t0)


def diameter_frequencies(sector, *, material: Material, clamp: str | None, diameters,
                         count: int, progress=None) -> dict[int, np.ndarray]:
    """{k: the lowest ``count`` flexible frequencies of nodal diameter k (pairs counted
    once)}: :func:`diameter_modes`'s frequencies, without expanding its vectors."""
    sec = _Sector(sector, material, clamp)
    return {k: omega if single(sec.layout, sec.n, k) else omega[::2]
            for k, omega, _ in _diameter_eigen(sec, diameters, count, None, progress)}


def craig_bampton(sector, *, material: Material, clamp: str | None, interface: sp.spmatrix,
                  diameters, interface_nodes=(), fixed_interface_frequency: float = 0.0,
                  progress=None) -> CyclicBasis:
    """The cyclic Craig-Bampton basis (module docstring), every nodal diameter in
    ``diameters``.

    interface : (r, ndof_full) the interface rows S on the full mesh.
    interface_nodes : sector nodes clamped for the fixed-interface modes (the nodes the rows
        read), needed when fixed_interface_frequency > 0.
    fixed_interface_frequency : rad/s, highest fixed-interface mode kept (0: none).
    A free structure (clamp None) is factorised with the shift K + M, and its rigid-body
    motions are put in the span and then dropped, so that the flexible vectors are
    M-orthogonal to them.
    """
    import time
    t0 = time.perf_counter()
    sec = _Sector(sector, material, clamp)
    fixed = None
    if fixed_interface_frequency > 0:
        if not len(interface_nodes):
            raise ValueError("fixed-interface modes need the interface nodes")
        fixed = _Sector(sector, material, clamp, extra_fixed=interface_nodes)
    S = sp.csr_matrix(interface)
    parts = []
    ks = _diameters(sec, diameters)
    for k in progress(ks) if progress else ks:
        Kk, Mk = sec.matrices(k)
        E = expansion(sec.layout, sec.n, k)
        rhs = np.asarray((E.T @ S.T).todense())
        if not np.abs(rhs).max() > 0:
            continue  # no interface load has a component in this nodal diameter
        v = []
        if sec.free and k <= 1:
            # the rigid-body motions R (the turn at k = 0, the two shifts at k = 1): the loads'
            # rigid part is taken out, f = g - M R R^T g, so that (K + M) x = f gives the
            # flexible response (R^T M x = 0), and R joins the span to be dropped by the Ritz
            w2, rigid = sec.eigen(k, 1, Kk, Mk)
            rigid = rigid[:, np.sqrt(np.abs(w2)) < _RIGID]
            rhs = rhs - Mk @ (rigid @ (rigid.T @ rhs))
            v.append(rigid)
        lu = spla.splu((Kk + Mk).tocsc() if sec.free else Kk)
        v.insert(0, lu.solve(rhs))
        if fixed is not None:
            v.append(_fixed_interface(sec, fixed, k, fixed_interface_frequency))
        omega, y = _ritz(Kk, Mk, np.hstack(v))
        keep = omega > _RIGID
        parts.append((_expand(sec, k, y[:, keep], E), omega[keep], k))
    return _collect(parts, time.perf_counter() - t0)


def _fixed_interface(sec: _Sector, fixed: _Sector, k: int, top: float) -> np.ndarray:
    """Fixed-interface modes of nodal diameter k up to ``top`` rad/s, in sec's reduced
    unknowns (zero on the interface nodes)."""
    Kf, Mf = fixed.matrices(k)
    one = single(fixed.layout, fixed.n, k)
    most = Kf.shape[0] // (1 if one else 2) - 2  # what the eigensolver can return
    count = min(4, most)
    while True:
        w2, z = fixed.eigen(k, count, Kf, Mf)
        if np.sqrt(max(w2.max(), 0.0)) > top or count >= most:
            break
        count = min(2 * count, most)
    z = z[:, np.sqrt(np.clip(w2, 0.0, None)) <= top]
    # fixed's independent nodes are a subset of sec's: insert zeros at the interface nodes
    ind, ind_f = sec.layout.independent_nodes, fixed.layout.independent_nodes
    pos = np.searchsorted(ind, ind_f)
    rows_one = (2 * pos[:, None] + np.arange(2)).ravel()
    copies = 1 if single(sec.layout, sec.n, k) else 2
    rows = np.concatenate([c * 2 * len(ind) + rows_one for c in range(copies)])
    out = np.zeros((copies * 2 * len(ind), z.shape[1]))
    out[rows] = z
    return out
