"""The disk's spring network fitted to target critical speeds (docs/calibration.md).

With the geometry, the materials and the stiff radial root spring fixed, the three remaining
springs of :func:`beam.bladed_disk` (root tangential, root rotational, root-to-root
coupling) are found by least squares on the relative errors of the bladed disk's lowest
frequency omega_bd(k) against k Omega_ct(k) - omega_c(k) (the casing ring's omega_c is fixed
by its own geometry), in log space from (1e6, 1e5, 1e6) (or from other starts: the problem
has local minima); the result is rounded to three significant digits and the critical speeds
Omega_ct = (omega_c + omega_bd) / k computed again with the rounded springs.
:func:`fit_springs` is the fit; ``docs/scripts/calibrate_beam.py`` and ``modalrub calibrate``
call it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from beam.modes import lowest_frequencies
from beam.structures import bladed_disk, ring
from meshing.geometry import BladedDisk, Casing

__all__ = ["PAPER_KS", "PAPER_TARGETS", "START", "SpringFit", "casing_frequencies",
           "disk_frequencies", "fit_springs"]

# Legrand et al. 2009: the analytical critical speeds of its beam model (docs/model.md 2,
# docs/calibration.md), rad/s, for k = 3, 4, 5
PAPER_KS = (3, 4, 5)
PAPER_TARGETS = (301.56, 343.58, 390.37)
START = (1e6, 1e5, 1e6)  # tangential N/m, rotational N m/rad, coupling N/m


@dataclass(frozen=True)
class SpringFit:
    """A fit's outcome, every array over ``ks``.

    springs : (tangential N/m, rotational N m/rad, coupling N/m), rounded to ``digits``
        significant digits.
    exact : the same at the least-squares optimum, unrounded.
    omega_c, omega_bd : the casing's and the disk's (rounded springs) lowest frequencies.
    critical_speeds : Omega_ct = (omega_c + omega_bd) / k with the rounded springs.
    residual : the largest relative error of Omega_ct against the targets, rounded springs.
    fit_residual : the same before rounding (the least-squares optimum).
    evaluations : frequency evaluations of the disk the fit took.
    """

    ks: tuple[int, ...]
    targets: tuple[float, ...]
    springs: tuple[float, float, float]
    exact: tuple[float, float, float]
    digits: int
    omega_c: np.ndarray
    omega_bd: np.ndarray
    critical_speeds: np.ndarray
    residual: float
    fit_residual: float
    evaluations: int


def disk_frequencies(disk: BladedDisk, springs: Sequence[float], ks, *, n_nodes: int,
                     young: float, density: float, root_radial: float) -> np.ndarray:
    """The bladed disk's lowest frequency (rad/s) at each nodal diameter of ``ks`` with the
    springs (tangential, rotational, coupling)."""
    tangential, rotational, coupling = (float(v) for v in springs)
    s = bladed_disk(disk, n_nodes=n_nodes, young=young, density=density,
                    root_radial=root_radial, root_tangential=tangential,
                    root_rotational=rotational, coupling=coupling)
    return lowest_frequencies(s, ks)


def casing_frequencies(casing: Casing, ks, *, n_elements: int, young: float,
                       density: float) -> np.ndarray:
    """The casing ring's lowest frequency (rad/s) at each nodal diameter of ``ks``."""
    return lowest_frequencies(ring(casing, n_elements=n_elements, young=young,
                                   density=density), ks)


def _round(value: float, digits: int) -> float:
    return float(f"{value:.{digits}g}")


def fit_springs(disk: BladedDisk, casing: Casing, *, ks: Sequence[int] = PAPER_KS,
                targets: Sequence[float] = PAPER_TARGETS, n_nodes: int = 10,
                young: float = 210e9, density: float = 7800.0, root_radial: float = 1e9,
                casing_elements: int = 40, casing_young: float = 70e9,
                casing_density: float = 2800.0,
                starts: Sequence[Sequence[float]] = (START,),
                digits: int = 3, tolerance: float | None = None,
                progress: Callable[[int, float], None] | None = None) -> SpringFit:
    """The springs that give the critical speeds ``targets`` (rad/s) at the nodal diameters
    ``ks`` for this disk and casing (module docstring). ``progress(evaluations, largest
    relative error so far)`` is called after each evaluation of the disk's frequencies.
    The least squares start from each point of ``starts`` in turn (springs as (tangential,
    rotational, coupling)) until one reaches the targets within ``tolerance`` (1e-8 without
    it): the problem has local minima (an N = 24 disk from (1e6, 1e5, 1e6) stops at 0.24%,
    from the N = 22 springs it is exact); the best optimum is kept.
    The springs are rounded to ``digits`` significant digits; with ``tolerance``, to more
    digits (at most 8) while the rounding alone takes Omega_ct further than ``tolerance``
    (relative) from the targets.

    ValueError when a target asks for a disk frequency omega_bd = k Omega_ct - omega_c that
    is not positive (the casing alone is above it)."""
    ks = tuple(int(k) for k in ks)
    targets = tuple(float(t) for t in targets)
    if len(ks) != len(targets) or not ks:
        raise ValueError(f"expected as many targets as nodal diameters, got {ks} and {targets}")
    k_arr, t_arr = np.array(ks, dtype=float), np.array(targets)
    omega_c = casing_frequencies(casing, ks, n_elements=casing_elements, young=casing_young,
                                 density=casing_density)
    wanted = k_arr * t_arr - omega_c
    for k, t, wc, w in zip(ks, targets, omega_c, wanted, strict=True):
        if not w > 0:
            raise ValueError(f"k = {k}: Omega_ct = {t:g} rad/s needs a disk frequency "
                             f"k Omega_ct - omega_c = {w:.2f} rad/s (the casing's omega_c is "
                             f"{wc:.2f} rad/s); expected a target above omega_c / k = "
                             f"{wc / k:.2f} rad/s")
    count = 0
    best = np.inf

    def frequencies(springs):
        return disk_frequencies(disk, springs, ks, n_nodes=n_nodes, young=young,
                                density=density, root_radial=root_radial)

    def residual(logp):
        nonlocal count, best
        r = frequencies(np.exp(logp)) / wanted - 1
        count += 1
        # Omega_ct's relative error is the disk's scaled by omega_bd / (k Omega_ct)
        best = min(best, float(np.max(np.abs(r * wanted / (k_arr * t_arr)))))
        if progress is not None:
            progress(count, best)
        return r

    exact, fit_residual = None, np.inf
    for start in starts:
        fit = least_squares(residual, np.log(np.asarray(start, dtype=float)))
        springs = tuple(float(v) for v in np.exp(fit.x))
        crit_exact = (omega_c + frequencies(springs)) / k_arr
        count += 1
        error = float(np.max(np.abs(crit_exact / t_arr - 1)))
        if error < fit_residual:
            exact, fit_residual = springs, error
        if fit_residual <= (1e-8 if tolerance is None else tolerance):
            break
    while True:
        springs = tuple(_round(v, digits) for v in exact)
        omega_bd = frequencies(springs)
        count += 1
        crit = (omega_c + omega_bd) / k_arr
        error = float(np.max(np.abs(crit / t_arr - 1)))
        if tolerance is None or digits >= 8 or error - fit_residual <= tolerance:
            break
        digits += 1
    return SpringFit(ks=ks, targets=targets, springs=springs, exact=exact, digits=digits,
                     omega_c=omega_c, omega_bd=omega_bd, critical_speeds=crit,
                     residual=error, fit_residual=fit_residual, evaluations=count)
