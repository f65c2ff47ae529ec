"""The interface fields of the compiled loop: blade tips and casing surface, gaps and their
gradients (docs/model.md 4.1; numba, no I/O).

Two named groups describe the structures to the loop (:func:`casing_group`,
:func:`blade_group`, made once per run by contact.integrator):

- ``Casing``: the angle of point 0 (rad), the radial values and d/ds at the n equally spaced
  points in the gap pass's form (``fields``, :func:`gap_fields`), and ``dirs`` = (radial,
  radial slope, tangential, tangential slope) (n, m_c; m per unit coordinate), the fields
  the contact directions interpolate;
- ``Blades``: the N tip angles theta_j (rad, rotating frame), the tip radius (m), the radial
  and tangential tip patterns in the gap pass's form (``fields``) and as ``dirs`` = (radial,
  tangential) (N, m_b).

Each compiled function takes the parts of the groups it reads; those of the gap pass are
inlined into the loop (contact.kernel: how the loop is compiled).

The gap pass writes into a :data:`Probe` of scratch arrays (kernel.workspace makes it): per
blade the casing element and Hermite weights (``eidx`` (N,), ``hw`` (N, 4)), the gaps ``g``,
the tip fields ``ub``, ``vt`` and their harmonics ``ydisk`` (2, N); per casing point the
radial values and slopes ``vn``, ``dvn`` and their harmonics ``ycas`` (2, n).

The gap of blade j at modal state x and time t is g_j = g0 + v_c(beta_j) - u_b^j with
beta_j = Omega t + theta_j + v_b^j / R_b, v_c the Hermite interpolant of the casing's radial
field in the element that holds beta_j (:func:`hermite`, the rule of
:func:`contact.plan.hermite_weights`). The element and the weights of each blade are stored
in the probe (``eidx``, ``hw``): within a step beta is frozen, so the gap is linear in x.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
import scipy.sparse as sp
from numba import njit

from contact.plan import hermite_weights

__all__ = ["Blades", "Casing", "Probe", "blade_group", "casing_group", "fourier_synthesis",
           "gap_fields", "hermite"]

Casing = namedtuple("Casing", ("angle0", "fields", "dirs"))
Blades = namedtuple("Blades", ("angles", "radius", "fields", "dirs"))
Probe = namedtuple("Probe", ("eidx", "hw", "g", "ub", "vt", "ydisk", "vn", "dvn", "ycas"))

hermite = njit(cache=True, _nrt=False, inline="always")(hermite_weights)


def fourier_synthesis(n: int) -> np.ndarray:
    """(n, n) orthogonal real Fourier basis of n equally spaced points: columns 1/sqrt(n),
    sqrt(2/n) cos(p theta_i), sqrt(2/n) sin(p theta_i) for p = 1 .. (n-1)/2, and the
    alternating column at p = n/2 for even n."""
    theta = 2 * np.pi * np.arange(n) / n
    cols = [np.full(n, 1 / math.sqrt(n))]
    for p in range(1, (n - 1) // 2 + 1):
        cols += [math.sqrt(2 / n) * np.cos(p * theta), math.sqrt(2 / n) * np.sin(p * theta)]
    if n % 2 == 0:
        cols.append(np.cos(n // 2 * theta) / math.sqrt(n))
    return np.ascontiguousarray(np.stack(cols, axis=1))


def _csr(matrix: np.ndarray):
    """(indptr, indices, data, ranged) of a matrix; ``ranged``: every row's columns are
    consecutive (the modes ordered by harmonic), so a row's product reads x contiguously."""
    c = sp.csr_matrix(matrix)
    c.sort_indices()
    ip, ix = c.indptr.astype(np.int64), c.indices.astype(np.int64)
    ranged = all(np.all(np.diff(ix[ip[r]:ip[r + 1]]) == 1) for r in range(ip.size - 1))
    return ip, ix, np.ascontiguousarray(c.data, dtype=float), bool(ranged)


def gap_fields(values: list[np.ndarray]):
    """The two fields ``values`` ((n, m_s) each, sampled at n equally spaced points) in the
    gap pass's form (:func:`_fields`): (F, spectral, CSR a, CSR b, dense a, dense b).

    The fields of a cyclic structure's modes are pure harmonics of the points: in the real
    Fourier basis F (:func:`fourier_synthesis`) each mode is two coefficients, so C = F^T
    values is sparse (entries below 1e-14 of the largest are the transform's round-off) and
    values = F C costs nnz(C) + n^2 instead of n m_s per evaluation. That form (``spectral``:
    F (n, n) and each C as a CSR) is used where it is cheaper; otherwise the values
    themselves, transposed ((m_s, n): each mode's column over the points contiguous). The
    parts of the form not used are empty.
    """
    n = values[0].shape[0]
    synth = fourier_synthesis(n)
    coefs = []
    for v in values:
        c = synth.T @ v
        c[np.abs(c) <= 1e-14 * max(np.abs(c).max(), 1e-300)] = 0.0
        coefs.append(c)
    spectral = sum(np.count_nonzero(c) for c in coefs) + len(values) * n * n < \
        sum(v.size for v in values)
    if spectral:
        basis = np.ascontiguousarray(synth)
        sparse = tuple(_csr(c) for c in coefs)
        dense = tuple(np.zeros((0, n)) for _ in values)
    else:
        basis = np.zeros((1, 1))
        sparse = tuple(_csr(np.zeros((1, 1))) for _ in values)
        dense = tuple(np.ascontiguousarray(np.asarray(v, dtype=float).T) for v in values)
    return (basis, spectral) + sparse + dense


def casing_group(face) -> Casing:
    """The casing of a modal interface as the loop reads it."""
    c = face.casing
    vc, dvc = np.ascontiguousarray(c.radial), np.ascontiguousarray(c.radial_slope)
    return Casing(angle0=float(c.angles[0]), fields=gap_fields([vc, dvc]),
                  dirs=(vc, dvc, np.ascontiguousarray(c.tangential),
                        np.ascontiguousarray(c.tangential_slope)))


def blade_group(face) -> Blades:
    """The blade tips of a modal interface as the loop reads them."""
    d = face.disk
    return Blades(angles=np.ascontiguousarray(d.angles, dtype=float), radius=float(d.radius),
                  fields=gap_fields([d.radial, d.tangential]),
                  dirs=(np.ascontiguousarray(d.radial), np.ascontiguousarray(d.tangential)))


@njit(cache=True, _nrt=False, inline="always")
def _locate(beta, ang0, n):
    """Element index e and local coordinate s in [0, 1) of angle beta on n equal elements."""
    if not np.isfinite(beta):  # a blown-up state: any valid index (the run stops at output)
        return 0, 0.0
    x = (beta - ang0) * (0.5 / np.pi)
    x = (x - np.floor(x)) * n
    e = int(x)  # x >= 0: truncation is the floor
    if e >= n:
        e = n - 1
    return e, x - e


@njit(cache=True, _nrt=False, inline="always")
def _element(beta, ang0, n):
    """The casing element (e, e + 1) under angle beta and the Hermite weights there."""
    e, s = _locate(beta, ang0, n)
    e1 = e + 1 if e + 1 < n else 0
    h0, h1, h2, h3 = hermite(s)
    return e, e1, h0, h1, h2, h3


@njit(cache=True, _nrt=False, fastmath=True, inline="always")
def _coefficients(field, x, offset, y, at):
    """y[at] = C x[offset:offset + m_s] for a CSR matrix C ``field`` = (indptr, indices,
    data, ranged); ``ranged`` when each row's columns are consecutive (read as a contiguous
    slice of x)."""
    ip, ix, dat, ranged = field
    # the indices as unsigned integers: numba's wrap-around of negative indices would keep
    # these loops from vectorising (a signed x[offset + ix[p]] costs about ten times as much)
    uoff = np.uint64(offset)
    for r in range(y.shape[1]):
        acc = 0.0
        p0, p1 = np.uint64(ip[r]), np.uint64(ip[r + 1])
        if ranged:
            if p1 > p0:
                base = uoff + np.uint64(ix[p0]) - p0
                for p in range(p0, p1):
                    acc += dat[p] * x[base + p]
        else:
            for p in range(p0, p1):
                acc += dat[p] * x[uoff + np.uint64(ix[p])]
        y[at, r] = acc


@njit(cache=True, _nrt=False, fastmath=True, inline="always")
def _fields(fields, x, offset, y, out_a, out_b):
    """out_a, out_b (n,): a structure's two fields at its n interface points for the modal
    state x (its coordinates x[offset:offset + m_s]), from their form ``fields``
    (:func:`gap_fields`). Spectral: the harmonics y (2, n) = (C_a x, C_b x), then both
    fields from each point's row of F at once; otherwise mode by mode over all points."""
    basis, spectral, ca, cb, da, db = fields
    n = out_a.shape[0]
    if spectral:
        _coefficients(ca, x, offset, y, 0)
        _coefficients(cb, x, offset, y, 1)
        for i in range(n):
            sa = 0.0
            sb = 0.0
            for k in range(n):
                sa += basis[i, k] * y[0, k]
                sb += basis[i, k] * y[1, k]
            out_a[i] = sa
            out_b[i] = sb
    else:
        for i in range(n):
            out_a[i] = 0.0
            out_b[i] = 0.0
        for l in range(da.shape[0]):
            xl = x[offset + l]
            if xl != 0.0:
                for i in range(n):
                    out_a[i] += da[l, i] * xl
                    out_b[i] += db[l, i] * xl


@njit(cache=True, _nrt=False, inline="always")
def fields_at(x, mc, disk_fields, casing_fields, probe):
    """Radial and tangential tip displacements (probe.ub, probe.vt, (N,)) and the casing's
    radial values and slopes at its points (probe.vn, probe.dvn, (n,)) for the modal state x
    (``disk_fields``, ``casing_fields``: the groups' ``fields``)."""
    _fields(disk_fields, x, mc, probe.ydisk, probe.ub, probe.vt)
    _fields(casing_fields, x, 0, probe.ycas, probe.vn, probe.dvn)


@njit(cache=True, _nrt=False, inline="always")
def gaps(x, t, mc, g0, speed, theta, radius, angle0, disk_fields, casing_fields, probe):
    """Gaps probe.g (N,) of the blades at angles theta (tip radius ``radius``) for state x at
    time t, the casing's point 0 at ``angle0``; stores each blade's casing element and Hermite
    weights (probe.eidx, probe.hw), and leaves the fields of :func:`fields_at` in the probe."""
    nb = theta.shape[0]
    eidx, hw, g, ub, vt, vn, dvn = probe.eidx, probe.hw, probe.g, probe.ub, probe.vt, \
        probe.vn, probe.dvn
    n = vn.shape[0]
    fields_at(x, mc, disk_fields, casing_fields, probe)
    inv_r = 1.0 / radius
    for j in range(nb):
        beta = speed * t + theta[j] + vt[j] * inv_r
        e, e1, h0, h1, h2, h3 = _element(beta, angle0, n)
        eidx[j] = e
        hw[j, 0] = h0
        hw[j, 1] = h1
        hw[j, 2] = h2
        hw[j, 3] = h3
        g[j] = g0 + h0 * vn[e] + h1 * dvn[e] + h2 * vn[e1] + h3 * dvn[e1] - ub[j]


@njit(cache=True, _nrt=False)
def gap_changes(dq, mc, disk_fields, casing_fields, probe, dg):
    """dg (N,): the change of every blade's gap for a change dq of the state, beta frozen
    (the stored elements and weights): dg_j = G_N,j . dq."""
    fields_at(dq, mc, disk_fields, casing_fields, probe)
    eidx, hw, ub, vn, dvn = probe.eidx, probe.hw, probe.ub, probe.vn, probe.dvn
    n = vn.shape[0]
    for j in range(dg.shape[0]):
        e = eidx[j]
        e1 = e + 1 if e + 1 < n else 0
        dg[j] = (hw[j, 0] * vn[e] + hw[j, 1] * dvn[e] + hw[j, 2] * vn[e1]
                 + hw[j, 3] * dvn[e1] - ub[j])


@njit(cache=True, _nrt=False, fastmath=True)
def casing_row(j, mc, eidx, hw, a, da, out):
    """out[:mc]: the casing field (a, da) (n, mc) interpolated at blade j's stored element and
    weights (the casing part of G_N,j from the radial fields, of G_T,j from the tangential)."""
    n = a.shape[0]
    e = eidx[j]
    e1 = e + 1 if e + 1 < n else 0
    h0, h1, h2, h3 = hw[j, 0], hw[j, 1], hw[j, 2], hw[j, 3]
    a0, d0, a1, d1 = a[e], da[e], a[e1], da[e1]  # rows: a contiguous, vectorised loop
    row = out[:mc]
    for l in range(row.shape[0]):
        row[l] = h0 * a0[l] + h1 * d0[l] + h2 * a1[l] + h3 * d1[l]


@njit(cache=True, _nrt=False, fastmath=True, inline="always")
def add_directions(j, mc, eidx, hw, casing_dirs, blade_dirs, wn, wt, out):
    """out (m,) += wn G_N,j + wt G_T,j from the stored element and weights of blade j (the
    groups' ``dirs``): the casing part interpolates the radial and tangential fields there,
    the disk part is minus the blade's radial and tangential rows."""
    vc, dvc, uc, duc = casing_dirs
    rb, tb = blade_dirs
    n = vc.shape[0]
    e = eidx[j]
    e1 = e + 1 if e + 1 < n else 0
    # the weights of the four rows (e, e + 1; value, slope) of each field, and the rows as
    # views: contiguous, vectorised loops
    n0, n1, n2, n3 = wn * hw[j, 0], wn * hw[j, 1], wn * hw[j, 2], wn * hw[j, 3]
    t0, t1, t2, t3 = wt * hw[j, 0], wt * hw[j, 1], wt * hw[j, 2], wt * hw[j, 3]
    v0, dv0, v1, dv1 = vc[e], dvc[e], vc[e1], dvc[e1]
    u0, du0, u1, du1 = uc[e], duc[e], uc[e1], duc[e1]
    casing = out[:mc]  # a view bounded by its own length: the loop vectorises
    for l in range(casing.shape[0]):
        casing[l] += (n0 * v0[l] + n1 * dv0[l] + n2 * v1[l] + n3 * dv1[l]
                      + t0 * u0[l] + t1 * du0[l] + t2 * u1[l] + t3 * du1[l])
    disk, rj, tj = out[mc:], rb[j], tb[j]
    for l in range(rj.shape[0]):
        disk[l] -= wn * rj[l] + wt * tj[l]


@njit(cache=True, _nrt=False)
def casing_rows(j, mc, eidx, hw, casing_dirs, gn, gt):
    """The casing parts of G_N,j and G_T,j (gn[:mc], gt[:mc]; the disk parts, -rb[j] and
    -tb[j], do not change and are set once)."""
    vc, dvc, uc, duc = casing_dirs
    casing_row(j, mc, eidx, hw, vc, dvc, gn)
    casing_row(j, mc, eidx, hw, uc, duc, gt)
