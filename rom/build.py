"""From the modes stage's :class:`~rom.modes.StructureModes` to the modal interface.

- :func:`orient_pair` turns the retained pair in its plane (an orthogonal 2 x 2 mix, which
  keeps it mass-orthonormal) so that mode 1's radial interface pattern is alpha cos(k theta)
  and mode 2's alpha sin(k theta), alpha > 0 (MODEL.md 3.3); the tangential pattern is used
  when the radial one vanishes (straight blades), and the fit is checked.
- :func:`reduced_interface` samples the two oriented pairs at the interface: the ROM.
- :func:`full_interface` samples the complete eigenbasis of the model's (M, K), when the
  modes file holds them: the full-order reference, an exact change of coordinates of the
  physical system with modal damping xi on every mode.
"""

from __future__ import annotations

import dataclasses
import hashlib

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rom.interface import ModalInterface, StructureInterface
from rom.modes import StructureModes

__all__ = ["FullOrderBasis", "full_interface", "orient_pair", "pattern_coefficients",
           "reduced_interface", "spectral_slopes"]

# a pattern whose k-harmonic fit leaves more than this relative residual is not a k-ND pair
_FIT_TOL = 1e-3
# cross terms of the oriented pair (sin part of mode 1, cos part of mode 2) relative to alpha
_ORIENT_TOL = 1e-6
# relative split of the pair's two frequencies above which mixing them is not allowed
_SPLIT_TOL = 1e-3
# below this fraction of the tangential amplitude the radial pattern cannot orient the pair
_RADIAL_FLOOR = 1e-6


def spectral_slopes(n: int) -> np.ndarray:
    """(n, n) matrix: values at n equally spaced points -> d/ds of their trigonometric
    interpolant at the points, s the element coordinate (ds = n dtheta / (2 pi)).

    The Nyquist harmonic (even n) is given zero derivative, so real data stay real.
    """
    freq = np.fft.fftfreq(n, d=1.0 / n)
    if n % 2 == 0:
        freq[n // 2] = 0.0
    d_theta = np.real(np.fft.ifft(1j * freq[:, None] * np.fft.fft(np.eye(n), axis=0), axis=0))
    return d_theta * (2 * np.pi / n)


def _ops(modes: StructureModes):
    """(radial, radial slope, tangential, tangential slope) sparse operators (n, ndof)."""
    rad, tan = sp.csr_matrix(modes.radial_op), sp.csr_matrix(modes.tangential_op)
    if modes.interpolation == "hermite":
        return rad, sp.csr_matrix(modes.radial_slope_op), tan, \
            sp.csr_matrix(modes.tangential_slope_op)
    if modes.interpolation == "fourier":
        d = sp.csr_matrix(spectral_slopes(modes.angles.size))
        return rad, d @ rad, tan, d @ tan
    return rad, None, tan, None


def pattern_coefficients(values: np.ndarray, angles: np.ndarray, k: int):
    """Least-squares fit of (n, 2) interface values by a cos(k theta) + b sin(k theta).

    Returns (C, residual): C (2, 2) with C[i] = (a_i, b_i) for mode i, and the fit's
    relative residual (0 for an exact k-harmonic pattern).
    """
    basis = np.stack([np.cos(k * angles), np.sin(k * angles)], axis=1)
    coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
    resid = values - basis @ coef
    scale = np.linalg.norm(values)
    return coef.T, float(np.linalg.norm(resid) / scale) if scale > 0 else np.inf


def orient_pair(modes: StructureModes):
    """The retained pair turned so that mode 1 ~ cos(k theta), mode 2 ~ sin(k theta).

    Returns
    -------
    pair : (ndof, 2) oriented, still mass-orthonormal.
    check : dict of the orientation's evidence (pattern used, fit residual, coefficients).
    """
    rad, _, tan, _ = _ops(modes)
    k = modes.k
    r, t = rad @ modes.pair, tan @ modes.pair
    by = "radial" if np.abs(r).max() > _RADIAL_FLOOR * np.abs(t).max() else "tangential"
    coef, resid = pattern_coefficients(r if by == "radial" else t, modes.angles, k)
    if resid > _FIT_TOL:
        raise ValueError(f"{modes.name}: the retained pair's {by} interface pattern is not a "
                         f"k = {k} harmonic (relative residual {resid:.2e} > {_FIT_TOL:g})")
    w, _, vt = np.linalg.svd(coef)
    turn = w @ vt  # orthogonal polar factor: turn^T coef is symmetric positive definite
    pair = modes.pair @ turn
    new = turn.T @ coef
    alpha = 0.5 * (new[0, 0] + new[1, 1])
    cross = max(abs(new[0, 1]), abs(new[1, 0]), abs(new[0, 0] - new[1, 1])) / alpha
    if not alpha > 0 or cross > _ORIENT_TOL:
        raise ValueError(f"{modes.name}: cannot orient the pair as a cos/sin couple "
                         f"(coefficients {new.tolist()})")
    return pair, {"oriented_by": by, "fit_residual": resid, "alpha": float(alpha),
                  "cross_terms": float(cross), "coefficients": new.tolist()}


def _flexibility(modes: StructureModes, rows: sp.csr_matrix) -> np.ndarray | None:
    """S M^-1 S^T for the stacked sampling rows, or None without a mass matrix."""
    if modes.mass is None:
        return None
    lu = spla.splu(sp.csc_matrix(modes.mass))
    x = lu.solve(np.asarray(rows.T.todense()))
    flex = rows @ x
    return 0.5 * (flex + flex.T)


def _structure(modes: StructureModes, basis: np.ndarray, omega: np.ndarray,
               gram: np.ndarray | None) -> StructureInterface:
    rad, rad_s, tan, tan_s = _ops(modes)
    stacked = [rad, tan] if modes.name == "disk" else [rad, rad_s, tan, tan_s]
    flex = _flexibility(modes, sp.vstack(stacked, format="csr"))
    return StructureInterface(
        name=modes.name, omega=np.asarray(omega, dtype=float),
        damping=np.full(omega.size, float(modes.damping)), angles=np.asarray(modes.angles),
        radius=float(modes.radius), radial=rad @ basis, tangential=tan @ basis,
        radial_slope=None if rad_s is None else rad_s @ basis,
        tangential_slope=None if tan_s is None else tan_s @ basis,
        flexibility=flex, gram=gram)


def _check_structures(disk: StructureModes, casing: StructureModes):
    if disk.name != "disk" or casing.name != "casing":
        raise ValueError("expected the disk's and the casing's modes, in that order")
    if disk.k != casing.k:
        raise ValueError(f"the disk's pair has k = {disk.k}, the casing's k = {casing.k}")
    if casing.interpolation == "points":
        raise ValueError("the casing needs an interpolation rule ('hermite' or 'fourier')")


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def reduced_interface(disk: StructureModes, casing: StructureModes) -> ModalInterface:
    """The ROM: each structure's oriented k-ND pair sampled at the interface."""
    _check_structures(disk, casing)
    info = {"model": disk.model, "reduction": "k-nodal-diameter pair of each structure",
            "source": _digest(disk.pair, casing.pair)}
    parts = {}
    for modes in (casing, disk):
        pair, check = orient_pair(modes)
        split = abs(modes.omega[1] - modes.omega[0]) / modes.omega.mean()
        if split > _SPLIT_TOL:
            raise ValueError(f"{modes.name}: the pair's frequencies {modes.omega.tolist()} "
                             f"differ by {split:.1e} (relative): not a degenerate pair")
        gram = None if modes.mass is None else pair.T @ (modes.mass @ pair)
        omega = np.full(2, modes.omega.mean())
        parts[modes.name] = _structure(modes, pair, omega, gram)
        for key, value in check.items():
            info[f"{modes.name}.{key}"] = value
        info[f"{modes.name}.frequency_split"] = float(split)
        for key, value in modes.info.items():
            info[f"{modes.name}.modes.{key}"] = value
    return ModalInterface(casing=parts["casing"], disk=parts["disk"], k=int(disk.k),
                          model=disk.model, info=info)


class FullOrderBasis:
    """The complete eigenbasis of both structures and its relation to the ROM's coordinates.

    interface : the ModalInterface over all modes (casing modes first, then the disk's).
    to_pair : (4, m) maps the full coordinates to the retained pairs' coordinates,
        q_pair = P^T M Phi q (P the oriented pairs); used for the outputs.
    pulse : (m,) the generalised force of a unit modal force on q_c1 (Phi_c^T M P_c1).
    """

    def __init__(self, interface: ModalInterface, to_pair: np.ndarray, pulse: np.ndarray):
        m = interface.casing.n_modes + interface.disk.n_modes
        if to_pair.shape != (4, m) or pulse.shape != (m,):
            raise ValueError("FullOrderBasis: to_pair must be (4, m) and pulse (m,)")
        self.interface, self.to_pair, self.pulse = interface, to_pair, pulse


def full_interface(disk: StructureModes, casing: StructureModes, *,
                   rigid_below: float = 1.0, max_frequency: float = np.inf) -> FullOrderBasis:
    """All modes of the model's (M, K) for both structures (the full-order reference).

    Modes below ``rigid_below`` rad/s are the free ring's rigid-body motions (two
    translations, one rotation; the beam casing is not held): they are left out, as the
    casing is held by the engine and the ROM has none either. ``max_frequency`` (rad/s)
    truncates the basis instead (a larger reduced model, for studies of the basis size);
    the default keeps every mode.
    """
    _check_structures(disk, casing)
    parts, blocks, pulses = {}, {}, {}
    for modes in (casing, disk):
        if modes.mass is None or modes.stiffness is None:
            raise ValueError(f"{modes.name}: the modes file holds no mass/stiffness "
                             "matrices; the full-order reference needs them")
        lam, phi = sla.eigh(modes.stiffness.toarray(), modes.mass.toarray())
        keep = (lam >= rigid_below**2) & (lam <= max_frequency**2)
        lam, phi = lam[keep], phi[:, keep]
        pair, _ = orient_pair(modes)
        proj = pair.T @ (modes.mass @ phi)  # (2, m): pair coordinates of each mode
        part = _structure(modes, phi, np.sqrt(lam), None)
        # the flexibility of what is integrated: S Phi Phi^T S^T of the kept modes (S M^-1 S^T
        # would also count the rigid-body or truncated modes, which are not integrated)
        rows = part.sampling()
        parts[modes.name] = dataclasses.replace(part, flexibility=rows @ rows.T)
        blocks[modes.name] = proj
        pulses[modes.name] = proj[0]
    mc = parts["casing"].n_modes
    md = parts["disk"].n_modes
    to_pair = np.zeros((4, mc + md))
    to_pair[:2, :mc] = blocks["casing"]
    to_pair[2:, mc:] = blocks["disk"]
    pulse = np.concatenate([pulses["casing"], np.zeros(md)])
    info = {"model": "beam-full", "reduction": "none (complete eigenbasis without the "
            f"rigid-body modes below {rigid_below:g} rad/s)" if np.isinf(max_frequency) else
            f"eigenbasis between {rigid_below:g} and {max_frequency:g} rad/s",
            "source": _digest(disk.pair, casing.pair)}
    face = ModalInterface(casing=parts["casing"], disk=parts["disk"], k=int(disk.k),
                          model="beam-full", info=info)
    return FullOrderBasis(face, to_pair, pulse)
