"""Reduced bases of one structure: which modes are integrated (``[rom] basis``).

Every basis is a set of m mass-orthonormal vectors Phi (ndof, m) with Phi^T K Phi =
diag(omega^2), so the integrator sees m independent modal oscillators whatever the kind; the
kinds differ in which subspace they span (docs/contact.md, "bases"):

- ``pair``: the retained k-nodal-diameter pair, oriented (docs/model.md 3.3; the paper's model);
- ``cutoff``: every eigenmode of (K, M) between ``rigid_below`` and ``max_frequency`` rad/s
  (``max_frequency`` = inf: the complete basis, the full-order reference);
- ``family``: the modes the N blade tips can couple to the retained k. Blade j sits at
  theta_j = Omega t + 2 pi j / N; a casing field cos(h beta) sampled there is, over the blades,
  the pattern cos(h theta_j + h Omega t): disk nodal diameter h mod N, folded to
  min(h mod N, N - h mod N). So the disk's k-family (nodal diameter k, every branch: blade
  modes included) couples to casing harmonics h = |k + r N| and |-k + r N|, r = 0, 1, ...:
  k, N - k, N + k, 2N - k, ... On a casing of n cyclic sectors (the beam ring's nodes) a
  harmonic h > n/2 is carried by the nodal diameter fold_n(h) (aliasing: cos(h theta_i) =
  cos((n - h) theta_i) at the nodes theta_i = 2 pi i / n), so the casing keeps the nodal
  diameters fold_n(h) of those h up to ``max_harmonic`` (default n). Within each kept nodal
  diameter, every mode up to ``max_frequency``. (Contact is unilateral: the multipliers,
  lambda_j >= 0, are not a k-pattern, so what lies outside the family is fed too; the family
  is the linear coupling's closure, to be measured against the reference.)
- ``craig-bampton``: the interface dof kept as physical coordinates (the disk's blade-tip
  radial and tangential displacements; the casing's contact line, which is every dof of the
  beam ring) through the static constraint modes K^-1 S^T, plus the fixed-interface modes
  (S x = 0) up to ``fixed_interface_frequency``. The span holds K^-1 S^T, so the basis
  reproduces the static interface flexibility S K^-1 S^T exactly. It is then diagonalised (a
  Ritz step, eigh(V^T K V, V^T M V), one nodal diameter at a time), which keeps its span and
  gives the modal form above.

Family bases need the structure's cyclic numbering (dof sector by sector, each sector in its
own rotated frame: ``StructureModes.sectors`` > 0); every kind but ``pair`` needs the mass and
stiffness matrices, which are solved here densely (the beam model). The 2D model's modes
files instead carry the sets these kinds are cut from (``StructureModes.mode_sets``), computed
by its modes stage on one cyclic sector per nodal diameter (``fem.bases``): the
Craig-Bampton basis itself, and eigenmodes of every nodal diameter up to a frequency, from
which 'cutoff' and 'family' keep theirs by the same rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from rom.modes import StructureModes

__all__ = ["BASIS_KINDS", "Basis", "family_diameters", "fold", "interface_rows",
           "structure_basis"]

BASIS_KINDS = ("pair", "cutoff", "family", "craig-bampton")
# rad/s: below this a mode is a rigid-body motion of the free ring (the casing is held by
# the engine and no basis integrates them)
RIGID_BELOW = 1.0


@dataclass(frozen=True)
class Basis:
    """m modes of one structure.

    vectors : (ndof, m) mass-orthonormal; omega : (m,) rad/s, increasing (the pair: its two
    frequencies' mean); labels : (m,) what each mode is ("pair cos", "pair sin", "nd 4",
    "h 18", ...: the nodal diameter of a cyclic family or the dominant interface harmonic).
    """

    kind: str
    vectors: np.ndarray
    omega: np.ndarray
    labels: tuple

    def __post_init__(self):
        m = self.omega.shape[0]
        if self.vectors.ndim != 2 or self.vectors.shape[1] != m or len(self.labels) != m:
            raise ValueError(f"Basis: {self.vectors.shape} vectors, {m} frequencies and "
                             f"{len(self.labels)} labels")
        if m == 0:
            raise ValueError(f"Basis({self.kind!r}): no mode retained")


def fold(h: int, n: int) -> int:
    """The nodal diameter (0 .. n/2) that carries harmonic h on n cyclic sectors."""
    r = h % n
    return min(r, n - r)


def family_diameters(k: int, n_blades: int, n_sectors: int, max_harmonic: int) -> list[int]:
    """Casing nodal diameters (on ``n_sectors``) coupled to the disk's k-family through
    ``n_blades`` blade tips: fold(h) for h = |+-k + r N| <= max_harmonic (module docstring)."""
    hs = set()
    for r in range(max_harmonic // n_blades + 2):
        for h in (k + r * n_blades, abs(-k + r * n_blades)):
            if h <= max_harmonic:
                hs.add(fold(h, n_sectors))
    return sorted(hs)


def interface_rows(modes: StructureModes) -> sp.csr_matrix:
    """The interface rows S (p, ndof): radial and tangential values, and for a Hermite
    casing their slopes (what the gaps and friction directions are built from)."""
    rows = [modes.radial_op, modes.tangential_op]
    if modes.interpolation == "hermite":
        rows += [modes.radial_slope_op, modes.tangential_slope_op]
    return sp.vstack(rows, format="csr")


def _matrices(modes: StructureModes, kind: str):
    if modes.mass is None or modes.stiffness is None:
        raise ValueError(f"{modes.name}: basis {kind!r} needs the structure's mass and "
                         f"stiffness matrices, which the {modes.model!r} modes file does "
                         "not hold; use basis = 'pair'")
    return modes.stiffness.toarray(), modes.mass.toarray()


def _ritz(k_mat, m_mat, v, low, high):
    """Modes of (K, M) in span(v) (every dof for v = None) with low <= omega <= high:
    (vectors, omega)."""
    if v is None:
        v = np.eye(k_mat.shape[0])
    kr, mr = v.T @ k_mat @ v, v.T @ m_mat @ v
    lam, y = sla.eigh(0.5 * (kr + kr.T), 0.5 * (mr + mr.T))
    omega = np.sqrt(np.clip(lam, 0.0, None))
    keep = (omega >= low) & (omega <= high)
    return v @ y[:, keep], omega[keep]


def _ritz_by_diameter(modes: StructureModes, k_mat, m_mat, v, low, high, diameters=None):
    """:func:`_ritz` in span(v), one nodal diameter at a time where the numbering is cyclic.

    The spaces used here (every dof, the Craig-Bampton space) are invariant under the cyclic
    shift, so they are the sum of their parts in each nodal diameter's real subspace; solving
    each part alone keeps every mode a pure nodal diameter (one eigenproblem over all would
    mix the nearly degenerate blade modes of different diameters). ``diameters`` keeps only
    those parts (default: all). Returns (vectors, omega, nodal diameters), sorted by
    frequency; diameters are -1 without a cyclic numbering.
    """
    n = modes.sectors
    if n <= 0:
        phi, omega = _ritz(k_mat, m_mat, v, low, high)
        return phi, omega, np.full(omega.size, -1)
    vectors, omegas, nds = [], [], []
    for p in range(n // 2 + 1) if diameters is None else diameters:
        q = _cyclic_subspace(modes.ndof, n, p)
        part = q @ (q.T @ v) if v is not None else q
        if v is not None:
            u, sv, _ = np.linalg.svd(part, full_matrices=False)
            if not sv.size or sv[0] == 0:
                continue
            part = u[:, sv > 1e-10 * sv[0]]
        phi, omega = _ritz(k_mat, m_mat, part, low, high)
        vectors.append(phi)
        omegas.append(omega)
        nds.append(np.full(omega.size, p))
    omega = np.concatenate(omegas)
    order = np.argsort(omega, kind="stable")
    return np.hstack(vectors)[:, order], omega[order], np.concatenate(nds)[order]


def _harmonics(modes: StructureModes, vectors: np.ndarray) -> np.ndarray:
    """Dominant harmonic (0 .. n/2) of each vector's interface pattern (radial and
    tangential values at the n equally spaced interface points)."""
    pattern = np.concatenate([(modes.radial_op @ vectors)[None],
                              (modes.tangential_op @ vectors)[None]])  # (2, n, m)
    power = (np.abs(np.fft.rfft(pattern, axis=1)) ** 2).sum(axis=0)  # (n//2 + 1, m)
    return np.argmax(power, axis=0)


def _labels(prefix: str, harmonics) -> tuple:
    return tuple(f"{prefix} {int(h)}" for h in harmonics)


def _cyclic_subspace(ndof: int, n_sectors: int, p: int) -> np.ndarray:
    """Orthonormal basis (ndof, q) of the real cyclic subspace of nodal diameter p: the cos
    and sin waves over the sectors times each sector dof (sector j's dof d is row
    j * ndof / n + d)."""
    sd = ndof // n_sectors
    j = np.arange(n_sectors)[:, None]
    waves = [np.cos(2 * np.pi * p * j / n_sectors)]
    if 0 < p and 2 * p != n_sectors:
        waves.append(np.sin(2 * np.pi * p * j / n_sectors))
    return np.hstack([np.kron(w / np.linalg.norm(w), np.eye(sd)) for w in waves])


def _label(modes: StructureModes, phi, nd) -> tuple:
    """"nd p" where the nodal diameter is known, else "h p" (the interface harmonic)."""
    if np.all(nd >= 0):
        return _labels("nd", nd)
    return _labels("h", _harmonics(modes, phi))


def _cutoff(modes: StructureModes, max_frequency: float) -> Basis:
    k_mat, m_mat = _matrices(modes, "cutoff")
    phi, omega, nd = _ritz_by_diameter(modes, k_mat, m_mat, None, RIGID_BELOW, max_frequency)
    return Basis("cutoff", phi, omega, _label(modes, phi, nd))


def _family(modes: StructureModes, *, k: int, n_blades: int, max_frequency: float,
            max_harmonic: int | None) -> Basis:
    k_mat, m_mat = _matrices(modes, "family")
    n = modes.sectors
    if n <= 0 or modes.ndof % n:
        raise ValueError(f"{modes.name}: basis 'family' needs the structure's cyclic "
                         "numbering (a modes file with sectors > 0)")
    phi, omega, nd = _ritz_by_diameter(modes, k_mat, m_mat, None, RIGID_BELOW, max_frequency,
                                       diameters=_family_of(modes.name, k, n_blades, n,
                                                            max_harmonic))
    return Basis("family", phi, omega, _label(modes, phi, nd))


def _family_of(name: str, k: int, n_blades: int, n_sectors: int,
               max_harmonic: int | None) -> list[int]:
    """The nodal diameters of a structure's family (module docstring): the disk's fold of k,
    the casing's family_diameters up to max_harmonic (default: its sector count)."""
    if name == "disk":
        return [fold(k, n_sectors)]
    return family_diameters(k, n_blades, n_sectors,
                            n_sectors if max_harmonic is None else max_harmonic)


def _craig_bampton(modes: StructureModes, max_frequency: float) -> Basis:
    k_mat, m_mat = _matrices(modes, "craig-bampton")
    s = interface_rows(modes).toarray()
    z = sla.null_space(s)  # fixed-interface space: S x = 0
    if z.shape[1] == 0:
        # every dof is an interface dof (the beam ring): the basis is the whole structure
        basis = _cutoff(modes, math.inf)
        return Basis("craig-bampton", basis.vectors, basis.omega, basis.labels)
    # static constraint modes K^-1 S^T (the structure is held: K is not singular)
    constraint = sla.solve(k_mat, s.T, assume_a="sym")
    fixed, _ = _ritz(k_mat, m_mat, z, 0.0, max_frequency)
    v, _ = np.linalg.qr(np.hstack([constraint, fixed]))
    phi, omega, nd = _ritz_by_diameter(modes, k_mat, m_mat, v, RIGID_BELOW, math.inf)
    return Basis("craig-bampton", phi, omega, _label(modes, phi, nd))


def structure_basis(modes: StructureModes, kind: str, *, max_frequency: float = math.inf,
                    n_blades: int | None = None, max_harmonic: int | None = None,
                    fixed_interface_frequency: float = 0.0) -> Basis:
    """The basis of one structure (module docstring); the pair is rom.build's (it is
    oriented with the interface).

    Parameters
    ----------
    modes : the structure's modes file.
    kind : one of BASIS_KINDS.
    max_frequency : rad/s, highest mode kept (cutoff, family).
    fixed_interface_frequency : rad/s, highest fixed-interface mode of craig-bampton (0: the
        constraint modes alone).
    n_blades : N, for the casing's family (default: ``modes.sectors`` for the disk).
    max_harmonic : highest casing harmonic of the family rule (default: the casing's sector
        count).
    """
    if kind in ("cutoff", "family", "craig-bampton") and modes.mode_sets:
        return _from_sets(modes, kind, max_frequency=max_frequency, n_blades=n_blades,
                          max_harmonic=max_harmonic)
    if kind == "cutoff":
        return _cutoff(modes, max_frequency)
    if kind == "family":
        return _family(modes, k=modes.k, n_blades=n_blades or modes.sectors,
                       max_frequency=max_frequency, max_harmonic=max_harmonic)
    if kind == "craig-bampton":
        return _craig_bampton(modes, fixed_interface_frequency)
    raise ValueError(f"basis must be one of {tuple(b for b in BASIS_KINDS if b != 'pair')} "
                     f"here, got {kind!r}")


def _from_sets(modes: StructureModes, kind: str, *, max_frequency: float,
               n_blades: int | None, max_harmonic: int | None) -> Basis:
    """A basis cut from the modes file's precomputed sets (module docstring)."""
    want = "craig-bampton" if kind == "craig-bampton" else "eigen"
    mset = modes.mode_sets.get(want)
    if mset is None:
        raise ValueError(f"{modes.name}: basis {kind!r} needs the modes stage's {want!r} set, "
                         f"which this modes file does not hold (it has "
                         f"{sorted(modes.mode_sets)}); rerun the modes stage")
    keep = np.ones(mset.omega.size, bool)
    if kind != "craig-bampton":
        if max_frequency > mset.top:
            raise ValueError(f"{modes.name}: basis {kind!r} up to {max_frequency:g} rad/s, but "
                             f"the modes file's eigenmodes reach {mset.top:g} rad/s only; "
                             "rerun the modes stage")
        keep = (mset.omega >= RIGID_BELOW) & (mset.omega <= max_frequency)
        if kind == "family":
            keep &= np.isin(mset.nd, _family_of(modes.name, modes.k, n_blades, mset.sectors,
                                                max_harmonic))
    if not keep.any():
        raise ValueError(f"{modes.name}: basis {kind!r} keeps no mode of the modes file's "
                         f"{want!r} set (check rom.max_frequency)")
    return Basis(kind, mset.vectors[:, keep], mset.omega[keep],
                 _labels("nd", mset.nd[keep]))
