"""From the modes stage's :class:`~rom.modes.StructureModes` to the modal interface.

- :func:`orient_pair` turns the retained pair in its plane (an orthogonal 2 x 2 mix, which
  keeps it mass-orthonormal) so that mode 1's radial interface pattern is alpha cos(k theta)
  and mode 2's alpha sin(k theta), alpha > 0 (docs/model.md 3.3); the tangential pattern is used
  when the radial one vanishes (straight blades), and the fit is checked.
- :func:`build_interface` samples a basis of each structure (rom.bases) at the interface;
  :func:`reduced_interface` is the paper's pair ROM, :func:`full_interface` the complete
  eigenbasis of the model's (M, K): the full-order reference.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rom.bases import Basis, structure_basis
from rom.files import content_digest
from rom.interface import ModalInterface, StructureInterface
from rom.modes import StructureModes

__all__ = ["build_interface", "full_interface", "orient_pair", "pattern_coefficients",
           "reduced_interface", "spectral_slopes"]

# a pattern whose k-harmonic fit leaves more than this relative residual is not a k-ND pair
_FIT_TOL = 1e-3
# cross terms of the oriented pair (sin part of mode 1, cos part of mode 2) relative to alpha
_ORIENT_TOL = 1e-6
# difference of the two members' amplitudes relative to alpha: a discretised ring samples
# its cos and sin patterns at different places of its elements (the 2D casing's face
# interpolation: 2.5e-6 measured with 15 mm P2 elements, 3e-11 with the default 10 mm)
_AMPLITUDE_TOL = 1e-4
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
    cross = max(abs(new[0, 1]), abs(new[1, 0])) / alpha
    mismatch = abs(new[0, 0] - new[1, 1]) / alpha
    if not alpha > 0 or cross > _ORIENT_TOL or mismatch > _AMPLITUDE_TOL:
        what = (f"cross terms {cross:.1e} > {_ORIENT_TOL:g}" if cross > _ORIENT_TOL else
                f"amplitudes differing by {mismatch:.1e} > {_AMPLITUDE_TOL:g}")
        raise ValueError(f"{modes.name}: cannot orient the pair as a cos/sin couple "
                         f"({what}; coefficients {new.tolist()})")
    return pair, {"oriented_by": by, "fit_residual": resid, "alpha": float(alpha),
                  "cross_terms": float(cross), "amplitude_mismatch": float(mismatch),
                  "coefficients": new.tolist()}


def _flexibility(modes: StructureModes, rows: sp.csr_matrix) -> np.ndarray | None:
    """S M^-1 S^T for the stacked sampling rows, or None without a mass matrix."""
    if modes.mass is None:
        return None
    lu = spla.splu(sp.csc_matrix(modes.mass))
    x = lu.solve(np.asarray(rows.T.todense()))
    flex = rows @ x
    return 0.5 * (flex + flex.T)


def _structure(modes: StructureModes, basis: Basis, flexibility: bool) -> StructureInterface:
    rad, rad_s, tan, tan_s = _ops(modes)
    stacked = [rad, tan] if modes.name == "disk" else [rad, rad_s, tan, tan_s]
    phi = basis.vectors
    gram = None if modes.mass is None else phi.T @ (modes.mass @ phi)
    return StructureInterface(
        name=modes.name, omega=np.asarray(basis.omega, dtype=float),
        damping=np.full(basis.omega.size, float(modes.damping)),
        angles=np.asarray(modes.angles), radius=float(modes.radius),
        radial=rad @ phi, tangential=tan @ phi,
        radial_slope=None if rad_s is None else rad_s @ phi,
        tangential_slope=None if tan_s is None else tan_s @ phi,
        flexibility=_flexibility(modes, sp.vstack(stacked, format="csr")) if flexibility
        else None, gram=gram, labels=basis.labels,
        stress=_project(modes.stress_op, phi), rotation=_project(modes.rotation_op, phi),
        **{name: None if getattr(modes, name) is None else
           np.asarray(getattr(modes, name), dtype=float)
           for name in ("stress_angles", "stress_radii", "rotation_angles")})


def _project(rows: sp.csr_matrix | None, phi: np.ndarray) -> np.ndarray | None:
    """(r, m) recovery rows on the basis (None without rows)."""
    return None if rows is None else np.ascontiguousarray(rows @ phi)


def _check_structures(disk: StructureModes, casing: StructureModes):
    if disk.name != "disk" or casing.name != "casing":
        raise ValueError("expected the disk's and the casing's modes, in that order")
    if disk.k != casing.k:
        raise ValueError(f"the disk's pair has k = {disk.k}, the casing's k = {casing.k}")
    if casing.interpolation == "points":
        raise ValueError("the casing needs an interpolation rule ('hermite' or 'fourier')")


def _oriented(modes: StructureModes, info: dict) -> np.ndarray:
    """The oriented pair, its checks recorded in ``info``."""
    pair, check = orient_pair(modes)
    split = abs(modes.omega[1] - modes.omega[0]) / modes.omega.mean()
    if split > _SPLIT_TOL:
        raise ValueError(f"{modes.name}: the pair's frequencies {modes.omega.tolist()} "
                         f"differ by {split:.1e} (relative): not a degenerate pair")
    for key, value in check.items():
        info[f"{modes.name}.{key}"] = value
    info[f"{modes.name}.frequency_split"] = float(split)
    for key, value in modes.info.items():
        info[f"{modes.name}.modes.{key}"] = value
    return pair


def build_interface(disk: StructureModes, casing: StructureModes, *, basis: str = "pair",
                    max_frequency: float = np.inf, max_harmonic: int | None = None,
                    fixed_interface_frequency: float = 0.0,
                    model: str | None = None) -> ModalInterface:
    """The modal interface of a basis kind (rom.bases) for both structures.

    ``max_frequency``, ``max_harmonic`` and ``fixed_interface_frequency`` size the basis
    (rom.bases.structure_basis); ``model`` names the model in the file (default: the modes
    files' model).
    """
    _check_structures(disk, casing)
    info = {"model": model or disk.model, "basis": basis,
            "source": content_digest(*(np.ascontiguousarray(a).tobytes()
                                       for a in (disk.pair, casing.pair)))}
    parts, blocks, peaks = {}, {}, {}
    for modes in (casing, disk):
        pair = _oriented(modes, info)
        if basis == "pair":
            b = Basis("pair", pair, np.full(2, float(modes.omega.mean())),
                      ("pair cos", "pair sin"))
        else:
            b = structure_basis(modes, basis, max_frequency=max_frequency,
                                n_blades=disk.angles.size, max_harmonic=max_harmonic,
                                fixed_interface_frequency=fixed_interface_frequency)
        parts[modes.name] = _structure(modes, b, flexibility=basis == "pair")
        # (2, m): the pair coordinates of each basis vector, P^T M Phi (the identity for the
        # pair; without a mass matrix only the pair itself can be related)
        blocks[modes.name] = np.eye(2) if basis == "pair" else pair.T @ (modes.mass @ b.vectors)
        rad, *_ = _ops(modes)
        peaks[modes.name] = float(np.abs(rad @ pair).max())
        info[f"{modes.name}.modes_retained"] = int(b.omega.size)
        info[f"{modes.name}.highest_frequency"] = float(b.omega.max())
    mc, md = parts["casing"].n_modes, parts["disk"].n_modes
    to_pair = np.zeros((4, mc + md))
    to_pair[:2, :mc] = blocks["casing"]
    to_pair[2:, mc:] = blocks["disk"]
    pulse = np.concatenate([blocks["casing"][0], np.zeros(md)])
    return ModalInterface(
        casing=parts["casing"], disk=parts["disk"], k=int(disk.k), model=info["model"],
        basis=basis, to_pair=to_pair, pulse=pulse,
        pair_omega=np.array([casing.omega.mean(), disk.omega.mean()]),
        pair_alpha=np.array([peaks["casing"], peaks["disk"]]), info=info)


def reduced_interface(disk: StructureModes, casing: StructureModes) -> ModalInterface:
    """The paper's ROM: each structure's oriented k-ND pair sampled at the interface."""
    return build_interface(disk, casing, basis="pair")


def full_interface(disk: StructureModes, casing: StructureModes, *,
                   max_frequency: float = np.inf) -> ModalInterface:
    """Every mode of the model's (M, K) for both structures: the full-order reference.

    The free ring's rigid-body motions (below rom.bases.RIGID_BELOW) are left out, as the
    casing is held by the engine and the ROM has none either: an exact change of coordinates
    of the held system, with modal damping xi on every mode. ``max_frequency`` truncates it
    (the ``cutoff`` basis).
    """
    return build_interface(disk, casing, basis="cutoff", max_frequency=max_frequency,
                           model="beam-full" if np.isinf(max_frequency) else None)
