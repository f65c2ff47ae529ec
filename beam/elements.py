"""Element matrices of the 1D beam model (docs/model.md 3.1).

Two element types, both with consistent mass:

- **frame**: a straight two-node Euler-Bernoulli element in the plane, three dof per node
  (u_x, u_y, gamma) in the global frame. Along the element (local axis x' at angle phi, length
  l) the axial displacement is linear (M1 = 1 - x, M2 = x) and the transverse one cubic
  Hermite (N1 = 1 - 3x^2 + 2x^3, N2 = l(x - 2x^2 + x^3), N3 = 3x^2 - 2x^3, N4 = l(-x^2 + x^3)),

      U = 1/2 int EA u'^2 + EI v''^2 dx,   T = 1/2 int rho A (u_dot^2 + v_dot^2) dx.

- **ring**: a curved element of a circle of radius R spanning the angle dtheta (arc length
  l = R dtheta), both the tangential u and the radial v displacement cubic Hermite in the
  path variable s in [0, 1]. Nodal dof (u, du/dxi, v, dv/dxi), xi the arc length (the slopes
  are dimensionless; d/ds = l d/dxi). v is positive outward and u counter-clockwise; the
  membrane strain and the change of curvature are

      eps = du/dxi + v / R,   kappa = (1/R) du/dxi - d2v/dxi2,
      U = 1/2 int EA eps^2 + EI kappa^2 dxi,   T = 1/2 int rho A (u_dot^2 + v_dot^2) dxi,

  rotary inertia neglected, as in the thin-ring formula of docs/model.md 2.
"""

from __future__ import annotations

import numpy as np

__all__ = ["frame_local", "frame_rotation", "frame_global", "ring_element", "hermite"]


def hermite(s: np.ndarray, length: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cubic Hermite shape functions on s in [0, 1] and their derivatives d/dxi, d2/dxi2.

    Parameters
    ----------
    s : (q,) positions in [0, 1].
    length : element length l (m); the slope shape functions carry the factor l, so the
        slope dof is d/dxi (xi = l s).

    Returns
    -------
    n, dn, ddn : (q, 4) the values, first and second derivatives with respect to xi of
        N1 .. N4 (order: value 1, slope 1, value 2, slope 2).
    """
    s = np.asarray(s, dtype=float)
    lo = length
    n = np.stack([1 - 3 * s**2 + 2 * s**3, lo * (s - 2 * s**2 + s**3),
                  3 * s**2 - 2 * s**3, lo * (-(s**2) + s**3)], axis=-1)
    dn = np.stack([(-6 * s + 6 * s**2) / lo, 1 - 4 * s + 3 * s**2,
                   (6 * s - 6 * s**2) / lo, -2 * s + 3 * s**2], axis=-1)
    ddn = np.stack([(-6 + 12 * s) / lo**2, (-4 + 6 * s) / lo,
                    (6 - 12 * s) / lo**2, (-2 + 6 * s) / lo], axis=-1)
    return n, dn, ddn


def frame_local(*, length: float, young: float, area: float, inertia: float,
                density: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass of a straight frame element in its own axes.

    Parameters
    ----------
    length : l (m); young : E (Pa); area : A (m^2); inertia : I (m^4); density : rho (kg/m^3).

    Returns
    -------
    k, m : (6, 6) for the dof (u1, v1, gamma1, u2, v2, gamma2), u axial, v transverse.
    """
    lo = length
    ea, ei, mu = young * area / lo, young * inertia / lo**3, density * area * lo
    k = np.zeros((6, 6))
    m = np.zeros((6, 6))
    ax, bd = [0, 3], [1, 2, 4, 5]
    k[np.ix_(ax, ax)] = ea * np.array([[1.0, -1.0], [-1.0, 1.0]])
    k[np.ix_(bd, bd)] = ei * np.array([[12, 6 * lo, -12, 6 * lo],
                                       [6 * lo, 4 * lo**2, -6 * lo, 2 * lo**2],
                                       [-12, -6 * lo, 12, -6 * lo],
                                       [6 * lo, 2 * lo**2, -6 * lo, 4 * lo**2]])
    m[np.ix_(ax, ax)] = mu / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
    m[np.ix_(bd, bd)] = mu / 420 * np.array([[156, 22 * lo, 54, -13 * lo],
                                             [22 * lo, 4 * lo**2, 13 * lo, -3 * lo**2],
                                             [54, 13 * lo, 156, -22 * lo],
                                             [-13 * lo, -3 * lo**2, -22 * lo, 4 * lo**2]])
    return k, m


def frame_rotation(angle: float) -> np.ndarray:
    """(6, 6) transformation global dof -> element dof for an element axis at ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    r = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    t = np.zeros((6, 6))
    t[:3, :3] = r
    t[3:, 3:] = r
    return t


def frame_global(p1: np.ndarray, p2: np.ndarray, *, young: float, area: float,
                 inertia: float, density: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and mass of the frame element from point p1 to p2 (m), global dof.

    Returns (6, 6) matrices for (u_x1, u_y1, gamma1, u_x2, u_y2, gamma2).
    """
    d = np.asarray(p2, dtype=float) - np.asarray(p1, dtype=float)
    length = float(np.hypot(*d))
    k, m = frame_local(length=length, young=young, area=area, inertia=inertia,
                       density=density)
    t = frame_rotation(float(np.arctan2(d[1], d[0])))
    return t.T @ k @ t, t.T @ m @ t


_GAUSS = np.polynomial.legendre.leggauss(5)  # exact to degree 9; the integrands are degree 6


def ring_element(*, radius: float, angle: float, young: float, area: float, inertia: float,
                 density: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass of a curved ring element (module docstring).

    Parameters
    ----------
    radius : R, mean radius (m); angle : the element's angular span (rad).
    young, area, inertia, density : E (Pa), A (m^2), I (m^4), rho (kg/m^3).

    Returns
    -------
    k, m : (8, 8) for the dof (u1, u1', v1, v1', u2, u2', v2, v2'), ' = d/dxi.
    """
    lo = radius * angle
    x, w = _GAUSS
    s = 0.5 * (x + 1.0)
    w = 0.5 * w * lo  # dxi = l ds
    n, dn, ddn = hermite(s, lo)
    iu, iv = [0, 1, 4, 5], [2, 3, 6, 7]
    nu = np.zeros((s.size, 8))
    nv = np.zeros((s.size, 8))
    eps = np.zeros((s.size, 8))
    kap = np.zeros((s.size, 8))
    nu[:, iu] = n
    nv[:, iv] = n
    eps[:, iu] = dn
    eps[:, iv] = n / radius
    kap[:, iu] = dn / radius
    kap[:, iv] = -ddn
    k = young * area * (eps.T * w) @ eps + young * inertia * (kap.T * w) @ kap
    m = density * area * ((nu.T * w) @ nu + (nv.T * w) @ nv)
    return k, m
