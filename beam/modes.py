"""The frequency table by nodal diameter and the retained, oriented pair of a beam structure."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beam.cyclic import cyclic_eigen, expand, mass_normalise, orient, sector_blocks
from beam.structures import BeamStructure

__all__ = ["BeamModes", "nodal_diameter_modes", "lowest_frequencies"]

# below this fraction of the tangential amplitude the radial one cannot orient the pair
_RADIAL_FLOOR = 1e-6


@dataclass(frozen=True)
class BeamModes:
    """Modes of a beam structure.

    ks : (m,) nodal diameters; frequencies : (m,) rad/s, the lowest mode of each.
    k : the retained nodal diameter; omega : (2,) rad/s, its pair's frequencies.
    pair : (ndof, 2) mass-normalised, M-orthogonal, oriented (docs/model.md 3.3): mode 1's radial
        interface pattern ~ cos(k theta), mode 2's ~ sin(k theta) (tangential when the radial
        one vanishes, as for straight blades); mode 2 is mode 1 turned by pi / (2k).
    oriented_by : "radial" or "tangential".
    """

    ks: np.ndarray
    frequencies: np.ndarray
    k: int
    omega: np.ndarray
    pair: np.ndarray
    oriented_by: str

    def __post_init__(self):
        if self.ks.shape != self.frequencies.shape or self.ks.ndim != 1:
            raise ValueError("ks and frequencies must be 1D arrays of one length")
        if self.omega.shape != (2,) or self.pair.ndim != 2 or self.pair.shape[1] != 2:
            raise ValueError("omega must be (2,) and pair (ndof, 2)")


def lowest_frequencies(structure: BeamStructure, ks) -> np.ndarray:
    """Lowest natural frequency (rad/s) for each nodal diameter in ``ks``, shape (len(ks),)."""
    return _table(*_blocks(structure), ks)


def _blocks(structure: BeamStructure) -> tuple[np.ndarray, np.ndarray]:
    """First block rows of the stiffness and the mass."""
    n = structure.n_sectors
    return sector_blocks(structure.stiffness, n), sector_blocks(structure.mass, n)


def _table(kb: np.ndarray, mb: np.ndarray, ks) -> np.ndarray:
    return np.array([cyclic_eigen(kb, mb, int(k), 1)[0][0] for k in ks])


def nodal_diameter_modes(structure: BeamStructure, *, ks, k: int) -> BeamModes:
    """Frequency table over ``ks`` and the oriented lowest pair of nodal diameter ``k``.

    Parameters
    ----------
    structure : an assembled beam structure.
    ks : nodal diameters of the table, each in [0, N/2].
    k : the retained nodal diameter, 0 < k < N/2 (a travelling-wave pair).
    """
    n = structure.n_sectors
    ks = np.asarray(ks, dtype=np.int64)
    if np.any(ks < 0) or np.any(2 * ks > n):
        raise ValueError(f"nodal diameters must lie in [0, {n // 2}] for {n} sectors")
    if not 0 < 2 * k < n:
        raise ValueError(f"the retained nodal diameter must lie in [1, {(n - 1) // 2}], got {k}")
    kb, mb = _blocks(structure)
    freqs = _table(kb, mb, ks)
    omega, z = cyclic_eigen(kb, mb, k, 1)
    z = z[:, 0]
    rad, tan = structure.reference_dofs
    by = "radial" if abs(z[rad]) > _RADIAL_FLOOR * abs(z[tan]) else "tangential"
    z = orient(z, rad if by == "radial" else tan)
    pair = mass_normalise(expand(z, k, n), structure.mass)
    return BeamModes(ks=ks, frequencies=freqs, k=int(k), omega=np.array([omega[0], omega[0]]),
                     pair=pair, oriented_by=by)
