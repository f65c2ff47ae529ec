"""Modes of a cyclically symmetric structure by nodal diameter (docs/model.md 3.2).

The dof vector is ordered sector by sector, each sector's dof in its own rotated frame, so the
stiffness and mass matrices are block-circulant: block (n, n + m) = B_m for every n. A
k-nodal-diameter motion u_n = Re(z exp(i n k a)), a = 2 pi / N, reduces the problem to the
Hermitian sector problem

    (K^(k) - omega^2 M^(k)) z = 0,   K^(k) = sum_m B_m exp(i m k a),

which is the complex form of the real (x_c, x_s) system of docs/model.md 3.2 (z = x_c + i x_s).
Each eigenvector gives the exact degenerate pair u^1_n = Re(z e^{i n k a}) and
u^2_n = Im(z e^{i n k a}) for 0 < k < N/2, so no degenerate eigenvalues of the full problem
have to be told apart; for k = 0 and k = N/2 the mode is single and z is real.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp

__all__ = ["sector_blocks", "cyclic_matrix", "cyclic_eigen", "expand", "orient",
           "mass_normalise"]


def sector_blocks(matrix: sp.spmatrix, n_sectors: int) -> np.ndarray:
    """The first block row B_m = A[0, m] of a block-circulant matrix.

    Parameters
    ----------
    matrix : (N nb, N nb) sparse, block-circulant.
    n_sectors : N.

    Returns
    -------
    (N, nb, nb) dense blocks.
    """
    ndof = matrix.shape[0]
    if ndof % n_sectors:
        raise ValueError(f"{ndof} dof cannot be split into {n_sectors} sectors")
    nb = ndof // n_sectors
    row = sp.csr_matrix(matrix)[:nb].toarray()
    return row.reshape(nb, n_sectors, nb).transpose(1, 0, 2)


def cyclic_matrix(blocks: np.ndarray, k: int) -> np.ndarray:
    """K^(k) = sum_m B_m exp(i m k a), (nb, nb) complex Hermitian, from (N, nb, nb) blocks."""
    n = blocks.shape[0]
    phase = np.exp(2j * np.pi * k * np.arange(n) / n)
    a = np.tensordot(phase, blocks, axes=1)
    return 0.5 * (a + a.conj().T)


def cyclic_eigen(k_blocks: np.ndarray, m_blocks: np.ndarray, k: int,
                 n_modes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs of the k-nodal-diameter sector problem.

    Parameters
    ----------
    k_blocks, m_blocks : (N, nb, nb) first block rows of the stiffness and mass.
    k : nodal diameter, 0 <= k <= N/2.
    n_modes : how many of the lowest to return (all if None).

    Returns
    -------
    omega : (n,) rad/s, ascending (negative round-off clipped to 0).
    z : (nb, n) complex sector vectors, z^H M^(k) z = 1.
    """
    kk = cyclic_matrix(k_blocks, k)
    mk = cyclic_matrix(m_blocks, k)
    nb = kk.shape[0]
    sub = None if n_modes is None else (0, min(n_modes, nb) - 1)
    lam, z = la.eigh(kk, mk, subset_by_index=sub)
    return np.sqrt(np.clip(lam, 0.0, None)), z


def expand(z: np.ndarray, k: int, n_sectors: int) -> np.ndarray:
    """The full-structure pair of a sector vector.

    Parameters
    ----------
    z : (nb,) complex sector vector.

    Returns
    -------
    (N nb, 2) real: column 0 u_n = Re(z e^{i n k a}), column 1 Im(z e^{i n k a}) (zero for
    k = 0 and k = N/2 when z is real).
    """
    phase = np.exp(2j * np.pi * k * np.arange(n_sectors) / n_sectors)
    full = (phase[:, None] * z[None, :]).ravel()
    return np.stack([full.real, full.imag], axis=1)


def orient(z: np.ndarray, reference: int) -> np.ndarray:
    """Turn z in its pair so that dof ``reference`` follows cos(k theta_n) in mode 1.

    Multiplying z by exp(-i arg z_ref) makes z_ref real positive: the reference dof then moves
    as |z_ref| cos(n k a) in mode 1 and |z_ref| sin(n k a) in mode 2 (docs/model.md 3.3); mode 2 is
    mode 1 turned by pi / (2k) counter-clockwise.
    """
    ref = z[reference]
    if ref == 0:
        raise ValueError("the reference dof does not move in this mode")
    return z * (abs(ref) / ref)


def mass_normalise(pair: np.ndarray, mass: sp.spmatrix) -> np.ndarray:
    """Scale each column of (ndof, c) ``pair`` to unit modal mass (columns of zeros kept)."""
    m = np.einsum("ij,ij->j", pair, mass @ pair)
    scale = np.where(m > 0, 1.0 / np.sqrt(np.where(m > 0, m, 1.0)), 0.0)
    return pair * scale
