"""Nodal-diameter mode pairs of a cyclic structure: per-k sector solves, or the full annulus.

Orchestration only: assembly (``fem.assemble``), reduction (``fem.cyclic``) and eigensolves
(``fem.eigen``) are the kernels. Meshes are :class:`meshing.mesh.MeshData`; the full mesh
must be ``meshing.mesh.full_mesh(sector)`` (its node numbering is sector by sector).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from fem.assemble import elasticity_matrices
from fem.cyclic import (
    CyclicReduction,
    SectorLayout,
    cyclic_transformation,
    expand_pair,
    full_matrix,
    sector_layout,
)
from fem.eigen import lowest_modes

__all__ = ["Material", "CyclicModes", "sector_matrices", "cyclic_modes", "full_annulus_modes",
           "nodal_diameters"]

# frequencies below this (rad/s) are rigid-body modes of a free structure
_RIGID = 1.0


@dataclass(frozen=True)
class Material:
    """Plane-stress material and out-of-plane width (SI)."""

    young: float
    poisson: float
    density: float
    width: float


@dataclass(frozen=True)
class CyclicModes:
    """Result of :func:`cyclic_modes` / :func:`full_annulus_modes`.

    ks : (m,) nodal diameters; omega : (m, 2) rad/s, the lowest pair of each k (its two
    frequencies); k : the retained nodal diameter; pair : (2 n_full, 2) the retained pair on
    the full mesh, mass-normalised (mode 2 = mode 1 a quarter wavelength on for the sector
    solve; any orthonormal basis of the pair for the full solve); mass, stiffness :
    (2 n_full, 2 n_full) full-mesh matrices with clamped dofs decoupled (unit mass, zero
    stiffness); seconds : wall time of assembly and solves; info : provenance.
    """

    ks: np.ndarray
    omega: np.ndarray
    k: int
    pair: np.ndarray
    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    seconds: dict
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.omega.shape != (len(self.ks), 2):
            raise ValueError("omega must be (len(ks), 2)")
        if self.pair.ndim != 2 or self.pair.shape[1] != 2:
            raise ValueError("pair must be (ndof, 2)")
        if self.k not in self.ks:
            raise ValueError(f"retained k = {self.k} is not among ks")


def sector_matrices(sector, material: Material) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """K, M of the sector mesh (dof 2 i + c)."""
    return elasticity_matrices(sector.points, sector.cells, degree=sector.order,
                               young=material.young, poisson=material.poisson,
                               density=material.density, width=material.width)


def _layout(sector, clamp: str | None) -> SectorLayout:
    fixed = sector.groups[clamp] if clamp else np.zeros(0, int)
    return sector_layout(len(sector.points), sector.groups["left_cut"],
                         sector.groups["right_cut"], fixed, sector.sector_angle)


def _decouple(A: sp.spmatrix, fixed_dofs: np.ndarray, diagonal: float) -> sp.csr_matrix:
    """Zero the rows and columns of fixed dofs, put ``diagonal`` on their diagonal."""
    keep = np.ones(A.shape[0])
    keep[fixed_dofs] = 0.0
    D = sp.diags(keep)
    fix = np.zeros(A.shape[0])
    fix[fixed_dofs] = diagonal
    return (D @ A @ D + sp.diags(fix)).tocsr()


def _full_fixed_dofs(layout: SectorLayout, n_sectors: int) -> np.ndarray:
    own = layout.owned_nodes
    local = np.full(layout.n_nodes, -1)
    local[own] = np.arange(len(own))
    fixed_own = local[np.intersect1d(layout.fixed, own)]
    nodes = (np.arange(n_sectors)[:, None] * len(own) + fixed_own).ravel()
    return np.sort((2 * nodes[:, None] + np.arange(2)).ravel())


def cyclic_modes(sector, *, material: Material, ks, k: int, clamp: str | None = None,
                 progress=None) -> CyclicModes:
    """Lowest pair of every nodal diameter in ``ks`` from the sector (docs/model.md 3.2).

    Parameters
    ----------
    sector : the periodic sector mesh (groups "left_cut", "right_cut", and ``clamp``).
    material : plane-stress material.
    ks : nodal diameters, each with 0 < 2 k < N.
    k : the nodal diameter whose pair is expanded to the full mesh.
    clamp : name of the node group held at zero (the disk's "hub"), or None (free).
    progress : optional callable wrapping the iterable of ks (a progress bar).
    """
    n = sector.n_sectors
    ks = np.array(sorted(set(int(v) for v in ks)))
    if ks.size == 0 or ks.min() < 1 or (2 * ks.max() >= n):
        raise ValueError(f"nodal diameters must satisfy 0 < 2 k < N = {n}, got {ks.tolist()}")
    t0 = time.perf_counter()
    K, M = sector_matrices(sector, material)
    layout = _layout(sector, clamp)
    t1 = time.perf_counter()
    omega = np.empty((len(ks), 2))
    pair = None
    reduction = CyclicReduction(layout, K, M)
    for i, kk in enumerate(progress(ks) if progress else ks):
        Kk, Mk = reduction.matrices(int(kk))
        # the free structure has no rigid-body modes for k >= 2; k = 1 (free) has them
        w2, z = lowest_modes(Kk, Mk, count=2 if clamp or kk >= 2 else 4,
                             shift=0.0 if clamp else -1.0)
        if not clamp and kk == 1:
            keep = np.sqrt(np.abs(w2)) > _RIGID
            w2, z = w2[keep][:2], z[:, keep][:, :2]
        omega[i] = np.sqrt(w2[:2])
        if kk == k:
            pair = expand_pair(layout, n, int(kk), cyclic_transformation(layout, int(kk)),
                               z[:, 0])
    t2 = time.perf_counter()
    fixed = _full_fixed_dofs(layout, n)
    Mf = _decouple(full_matrix(layout, n, M), fixed, 1.0)
    Kf = _decouple(full_matrix(layout, n, K), fixed, 0.0)
    t3 = time.perf_counter()
    return CyclicModes(ks=ks, omega=omega, k=int(k), pair=pair, mass=Mf, stiffness=Kf,
                       seconds={"assemble": t1 - t0, "solve": t2 - t1, "expand": t3 - t2},
                       info={"solver": "cyclic sector, SLEPc shift-invert",
                             "sector_dofs": 2 * len(sector.points),
                             "full_dofs": Mf.shape[0]})


def nodal_diameters(vectors: np.ndarray, n_sectors: int, angle: float) -> np.ndarray:
    """Nodal diameter of each full-mesh vector (columns), by DFT over the sectors.

    vectors : (2 N m, q) on a full mesh numbered sector by sector (m nodes per sector).
    Returns (q,) ints in 0 .. N/2: the harmonic holding most of the energy of the vector's
    sector-frame components.
    """
    q = vectors.shape[1]
    u = vectors.reshape(n_sectors, -1, 2, q)
    local = np.empty_like(u)
    for s in range(n_sectors):
        c, si = np.cos(s * angle), np.sin(s * angle)
        # Q(-s a) u
        local[s, :, 0] = c * u[s, :, 0] + si * u[s, :, 1]
        local[s, :, 1] = -si * u[s, :, 0] + c * u[s, :, 1]
    power = (np.abs(np.fft.fft(local, axis=0)) ** 2).sum(axis=(1, 2))  # (N, q)
    p = np.argmax(power, axis=0)
    return np.minimum(p, n_sectors - p)


def full_annulus_modes(sector, *, material: Material, ks, k: int, clamp: str | None = None,
                       extra: int = 6) -> CyclicModes:
    """The same pairs from the full annulus (the check of :func:`cyclic_modes`).

    Assembles the full structure from rotated sector matrices (the full mesh of
    ``meshing.mesh.full_mesh``), solves for the lowest 2 len(ks) + extra (+3 rigid-body
    modes if free) eigenpairs and sorts them by nodal diameter.
    """
    n = sector.n_sectors
    ks = np.array(sorted(set(int(v) for v in ks)))
    t0 = time.perf_counter()
    K, M = sector_matrices(sector, material)
    layout = _layout(sector, clamp)
    Kf, Mf = full_matrix(layout, n, K), full_matrix(layout, n, M)
    fixed = _full_fixed_dofs(layout, n)
    free = np.setdiff1d(np.arange(Kf.shape[0]), fixed)
    t1 = time.perf_counter()
    count = 2 * len(ks) + extra + (0 if clamp else 3)
    w2, v = lowest_modes(Kf[free][:, free], Mf[free][:, free], count=count,
                         shift=0.0 if clamp else -1.0)
    t2 = time.perf_counter()
    vecs = np.zeros((Kf.shape[0], v.shape[1]))
    vecs[free] = v
    w = np.sqrt(np.abs(w2))
    flexible = w > _RIGID
    w, vecs = w[flexible], vecs[:, flexible]
    nd = nodal_diameters(vecs, n, sector.sector_angle)
    omega = np.empty((len(ks), 2))
    pair = None
    for i, kk in enumerate(ks):
        hit = np.flatnonzero(nd == kk)
        if len(hit) < 2:
            raise RuntimeError(f"full annulus: fewer than two modes with k = {kk} among the "
                               f"lowest {count}; raise 'extra'")
        omega[i] = w[hit[:2]]
        if kk == k:
            pair = vecs[:, hit[:2]]
    return CyclicModes(ks=ks, omega=omega, k=int(k), pair=pair,
                       mass=_decouple(Mf, fixed, 1.0), stiffness=_decouple(Kf, fixed, 0.0),
                       seconds={"assemble": t1 - t0, "solve": t2 - t1, "expand": 0.0},
                       info={"solver": "full annulus, SLEPc shift-invert",
                             "sector_dofs": 2 * len(sector.points), "full_dofs": Kf.shape[0]})


