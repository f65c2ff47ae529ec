"""The compiled time loop: explicit central differences in modal coordinates with contact.

Equations (docs/model.md 4.2-4.3), for the m = m_c + m_b modal coordinates q (casing first):

    q'' + diag(2 xi omega) q' + diag(omega^2) q = f(t) + sum_j lambda_j (G_N,j + mu G_T,j)

with central differences, a = 1 / (1/h^2 + xi omega / h) per mode:

    prediction   q_p = a * ((2/h^2 - omega^2) q_n + (xi omega / h - 1/h^2) q_{n-1} + f_n)
    correction   q_{n+1} = q_p + b * sum_j lambda_j (G_N,j + mu G_T,j)

with b = a for the reduced-space treatments and, for "lagrange", b = ``corr``: h^2 for the
paper's physical correction (the projection P^T M of h^2 M^-1 C lambda, docs/model.md 4.2 with
[M/h^2]^-1: the physical damping beyond the retained modes is not known), or a where the
multipliers are the basis's own (exact for what is integrated).

G_N,j is the gradient of blade j's gap g_j = g0 + v_c(beta_j) - u_b^j with respect to q
(casing part: the Hermite-interpolated radial casing patterns at beta_j; disk part: minus the
radial tip pattern), G_T,j the sliding-friction direction (casing part: the tangential
casing patterns at beta_j, pushing the casing forward; disk part: minus the tangential tip
pattern, braking the blade). beta_j = Omega t + theta_j + v_b^j / R_b is frozen at the
prediction within a step (the gap is linear in q at fixed beta).

The multipliers lambda >= 0 (N, force) come from one of three treatments (``method``):

0. "lagrange": W_ij = c_N,i^T F (c_N,j + mu c_T,j) from an interface flexibility F given by
   the caller, W_AA lambda_A = -g_A on the active set A, which starts with the penetrating
   blades, drops a blade with lambda < 0 and adds one that the correction would make
   penetrate. F = h^2 S M^-1 S^T is the paper's physical correction, projected on the modes;
   F = S diag(a) S^T (S the basis sampled at the interface) gives the exact multipliers of
   the integrated model, the same problem as "lcp" solved directly (the bases with many modes).
1. "lcp": the same complementarity in the reduced space, W = G_N diag(a) (G_N + mu G_T)^T
   (rank <= m < N), solved by projected Gauss-Seidel over all blades: the reduced model's
   gaps after correction are >= 0 with lambda g = 0, to the tolerance ``lcp_tol``.
2. "penalty": lambda_j = k_p max(-g_j, 0) from the state q_n, applied as a force of step n.

No I/O, no Python per step; all outputs go into preallocated arrays.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

__all__ = ["ENERGY_NAMES", "RunStats", "STATUS_COMPLETED", "STATUS_DIVERGED",
           "STATUS_NONFINITE", "STAT_NAMES", "hermite_weights", "integrate"]

STATUS_COMPLETED, STATUS_DIVERGED, STATUS_NONFINITE = 0, 1, 2
_TINY = 1e-200
STAT_NAMES = ("steps", "status", "outputs", "contact_steps", "blade_contact_steps",
              "max_penetration", "max_amplitude_casing", "max_amplitude_disk",
              "max_multiplier", "solver_failures", "first_solver_failure")
# what a run returns: steps done, status, outputs kept, steps with contact, blade-steps with
# contact, largest penetration after correction (m), largest radial amplitudes (m), largest
# multiplier (N), solver failures (contact steps whose solver hit its iteration cap or met a
# singular system: the correction applied there is not a solution) and the time of the
# first one (s; -1 when there is none)
RunStats = namedtuple("RunStats", STAT_NAMES)
ENERGY_NAMES = ("energy_casing", "energy_disk", "damping_loss", "normal_work", "friction_work",
                "pulse_work")


@njit(cache=True)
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


@njit(cache=True)
def hermite_weights(s):
    """The casing's surface rule: cubic Hermite weights at s in [0, 1] of (value e, slope e,
    value e + 1, slope e + 1), H1 = 1 - 3s^2 + 2s^3, H2 = s - 2s^2 + s^3, H3 = 3s^2 - 2s^3,
    H4 = -s^2 + s^3 (rom.interface). Scalars in the kernel, arrays from numpy callers."""
    s2 = s * s
    s3 = s2 * s
    return 1.0 - 3.0 * s2 + 2.0 * s3, s - 2.0 * s2 + s3, 3.0 * s2 - 2.0 * s3, -s2 + s3


@njit(cache=True)
def _element(beta, ang0, n):
    """The casing element (e, e + 1) under angle beta and the Hermite weights there."""
    e, s = _locate(beta, ang0, n)
    e1 = e + 1 if e + 1 < n else 0
    h0, h1, h2, h3 = hermite_weights(s)
    return e, e1, h0, h1, h2, h3


@njit(cache=True, fastmath=True)
def _dot(a, x, offset):
    """sum_l a[l] x[offset + l] (a contiguous row; vectorised)."""
    s = 0.0
    for l in range(a.shape[0]):
        s += a[l] * x[offset + l]
    return s


@njit(cache=True, fastmath=True)
def _field(field, synth, spectral, x, offset, y, out):
    """out (n,) = a field's values at the n interface points for the modal state x.

    ``field`` = (indptr, indices, data): a CSR (n, m_s) matrix of the field's coefficients per
    mode (over x[offset:offset + m_s]). With ``spectral`` the rows are the real Fourier
    harmonics of the points and out = synth @ (C x) (a mode of a cyclic structure is two
    numbers there); otherwise the rows are the points and out = C x.
    """
    ip, ix, dat = field
    n = out.shape[0]
    dst = y if spectral else out
    for r in range(n):
        acc = 0.0
        for p in range(ip[r], ip[r + 1]):
            acc += dat[p] * x[offset + ix[p]]
        dst[r] = acc
    if spectral:
        for i in range(n):
            out[i] = _dot(synth[i], y, 0)


@njit(cache=True)
def _fields(x, mc, disk, casing, ub, vt, vn, dvn, ydisk, ycas):
    """Radial and tangential tip displacements ub, vt (N,) and the casing's radial values and
    slopes vn, dvn (n,) at its points, for the modal state x."""
    dsynth, dspec, rad, tan = disk
    csynth, cspec, val, slope = casing
    _field(rad, dsynth, dspec, x, mc, ydisk, ub)
    _field(tan, dsynth, dspec, x, mc, ydisk, vt)
    _field(val, csynth, cspec, x, 0, ycas, vn)
    _field(slope, csynth, cspec, x, 0, ycas, dvn)


@njit(cache=True)
def _gaps(x, t, mc, theta, rtip, ang0, g0, omega_rot, disk, casing, eidx, hw, g, ub, vt, vn,
          dvn, ydisk, ycas):
    """Gaps g (N,) of all blades at state x and time t; stores each blade's casing element and
    Hermite weights, and leaves the fields of :func:`_fields` in ub, vt, vn, dvn."""
    nb = theta.shape[0]
    n = vn.shape[0]
    _fields(x, mc, disk, casing, ub, vt, vn, dvn, ydisk, ycas)
    inv_r = 1.0 / rtip
    for j in range(nb):
        beta = omega_rot * t + theta[j] + vt[j] * inv_r
        e, e1, h0, h1, h2, h3 = _element(beta, ang0, n)
        eidx[j] = e
        hw[j, 0] = h0
        hw[j, 1] = h1
        hw[j, 2] = h2
        hw[j, 3] = h3
        g[j] = g0 + h0 * vn[e] + h1 * dvn[e] + h2 * vn[e1] + h3 * dvn[e1] - ub[j]


@njit(cache=True)
def _gap_changes(dq, mc, disk, casing, eidx, hw, dg, ub, vt, vn, dvn, ydisk, ycas):
    """dg (N,): the change of every blade's gap for a change dq of the state, beta frozen
    (the stored elements and weights): dg_j = G_N,j . dq."""
    n = vn.shape[0]
    _fields(dq, mc, disk, casing, ub, vt, vn, dvn, ydisk, ycas)
    for j in range(dg.shape[0]):
        e = eidx[j]
        e1 = e + 1 if e + 1 < n else 0
        dg[j] = (hw[j, 0] * vn[e] + hw[j, 1] * dvn[e] + hw[j, 2] * vn[e1]
                 + hw[j, 3] * dvn[e1] - ub[j])


@njit(cache=True)
def _gradient_row(j, mc, eidx, hw, a, da, b, out):
    """out (m,): the casing field (a, da) interpolated at blade j's stored element and
    weights, then minus the blade's row b[j] (G_N,j from the radial fields, G_T,j from the
    tangential ones)."""
    _casing_row(j, mc, eidx, hw, a, da, out)
    for l in range(b.shape[1]):
        out[mc + l] = -b[j, l]


@njit(cache=True, fastmath=True)
def _casing_row(j, mc, eidx, hw, a, da, out):
    """out[:mc]: the casing part of :func:`_gradient_row`."""
    n = a.shape[0]
    e = eidx[j]
    e1 = e + 1 if e + 1 < n else 0
    h0, h1, h2, h3 = hw[j, 0], hw[j, 1], hw[j, 2], hw[j, 3]
    for l in range(mc):
        out[l] = h0 * a[e, l] + h1 * da[e, l] + h2 * a[e1, l] + h3 * da[e1, l]


@njit(cache=True)
def _directions(j, mc, eidx, hw, vc, dvc, uc, duc, rb, tb, gn, gt):
    """G_N,j and G_T,j (m,) from the stored element and weights of blade j."""
    _gradient_row(j, mc, eidx, hw, vc, dvc, rb, gn)
    _gradient_row(j, mc, eidx, hw, uc, duc, tb, gt)


@njit(cache=True)
def _rows(j, mc, eidx, hw, vc, dvc, uc, duc, gn, gt):
    """The casing parts of G_N,j and G_T,j (gn[:mc], gt[:mc]; the disk parts, -rb[j] and
    -tb[j], do not change and are set once)."""
    _casing_row(j, mc, eidx, hw, vc, dvc, gn)
    _casing_row(j, mc, eidx, hw, uc, duc, gt)


@njit(cache=True)
def _w_physical(i, j, eidx, hw, n, nb, fc, fb, mu, scale):
    """W_ij = scale c_N,i^T F (c_N,j + mu c_T,j) from the interface flexibility blocks."""
    ei = eidx[i]
    ej = eidx[j]
    ei1 = ei + 1 if ei + 1 < n else 0
    ej1 = ej + 1 if ej + 1 < n else 0
    ri0, ri1, ri2, ri3 = ei, n + ei, ei1, n + ei1
    rj = (ej, n + ej, ej1, n + ej1)
    tj = (2 * n + ej, 3 * n + ej, 2 * n + ej1, 3 * n + ej1)
    w = 0.0
    for b in range(4):  # F is symmetric: read its rows of blade j (contiguous in memory)
        hb = hw[j, b]
        fr = fc[rj[b]]
        ft = fc[tj[b]]
        acc = (hw[i, 0] * (fr[ri0] + mu * ft[ri0]) + hw[i, 1] * (fr[ri1] + mu * ft[ri1])
               + hw[i, 2] * (fr[ri2] + mu * ft[ri2]) + hw[i, 3] * (fr[ri3] + mu * ft[ri3]))
        w += hb * acc
    # disk: c_N = -1 on radial dof i, c_T = -1 on tangential dof j
    w += fb[j, i] + mu * fb[nb + j, i]
    return scale * w


@njit(cache=True)
def _solve_dense(a, b, k):
    """Solve the leading k x k block of a x = b in place (partial pivoting); False if singular."""
    for c in range(k):
        p = c
        big = abs(a[c, c])
        for r in range(c + 1, k):
            if abs(a[r, c]) > big:
                big = abs(a[r, c])
                p = r
        if big == 0.0:
            return False
        if p != c:
            for cc in range(k):
                tmp = a[c, cc]
                a[c, cc] = a[p, cc]
                a[p, cc] = tmp
            tmp = b[c]
            b[c] = b[p]
            b[p] = tmp
        for r in range(c + 1, k):
            f = a[r, c] / a[c, c]
            if f != 0.0:
                for cc in range(c, k):
                    a[r, cc] -= f * a[c, cc]
                b[r] -= f * b[c]
    for c in range(k - 1, -1, -1):
        s = b[c]
        for cc in range(c + 1, k):
            s -= a[c, cc] * b[cc]
        b[c] = s / a[c, c]
    return True


@njit(cache=True)
def _column(j, eidx, hw, n, nb, fc, fb, mu, scale, wcol, have, x):
    """Cache column j of W (all rows) in wcol[:, j].

    x (2n,) scratch: x = F_rows (c_N,j + mu c_T,j) over the casing's radial value and slope
    rows (F symmetric: its rows of blade j's dofs are read contiguously); then
    W_ij = scale (c_N,i . x + disk part), the same sum as :func:`_w_physical`.
    """
    if have[j]:
        return
    e = eidx[j]
    e1 = e + 1 if e + 1 < n else 0
    for r in range(2 * n):
        x[r] = 0.0
    for b in range(4):
        if b == 0:
            rr, tt = e, 2 * n + e
        elif b == 1:
            rr, tt = n + e, 3 * n + e
        elif b == 2:
            rr, tt = e1, 2 * n + e1
        else:
            rr, tt = n + e1, 3 * n + e1
        hb = hw[j, b]
        if hb == 0.0:
            continue
        for r in range(2 * n):
            x[r] += hb * (fc[rr, r] + mu * fc[tt, r])
    for i in range(nb):
        ei = eidx[i]
        ei1 = ei + 1 if ei + 1 < n else 0
        w = (hw[i, 0] * x[ei] + hw[i, 1] * x[n + ei] + hw[i, 2] * x[ei1]
             + hw[i, 3] * x[n + ei1])
        wcol[i, j] = scale * (w + fb[j, i] + mu * fb[nb + j, i])
    have[j] = True


@njit(cache=True)
def _lagrange(g, eidx, hw, n, nb, fc, fb, mu, scale, lam, active, wmat, rhs, tol, wcol, have,
              xs):
    """Active-set solve of W_AA lambda_A = -g_A with lambda >= 0 and no new penetration.

    Columns of W are computed once per step, when their blade first enters the active set.
    Returns the number of solver failures (0 or 1). lam (N,) is overwritten.
    """
    na = 0
    for j in range(nb):
        lam[j] = 0.0
        have[j] = False
        if g[j] < 0.0:
            active[na] = j
            na += 1
    for _ in range(2 * nb + 2):
        if na == 0:
            return 0
        for b in range(na):
            _column(active[b], eidx, hw, n, nb, fc, fb, mu, scale, wcol, have, xs)
        for a in range(na):
            for b in range(na):
                wmat[a, b] = wcol[active[a], active[b]]
            rhs[a] = -g[active[a]]
        if not _solve_dense(wmat, rhs, na):
            for j in range(nb):
                lam[j] = 0.0
            return 1
        worst = -1
        low = 0.0
        for a in range(na):
            if rhs[a] < low:
                low = rhs[a]
                worst = a
        if worst >= 0:  # drop the most negative multiplier
            active[worst] = active[na - 1]
            na -= 1
            continue
        for j in range(nb):
            lam[j] = 0.0
        for a in range(na):
            lam[active[a]] = rhs[a]
        # would the correction make an inactive blade penetrate?
        worst = -1
        low = -tol
        for i in range(nb):
            if lam[i] > 0.0:
                continue
            inside = False
            for a in range(na):
                if active[a] == i:
                    inside = True
            if inside:
                continue
            gi = g[i]
            for a in range(na):
                gi += wcol[i, active[a]] * rhs[a]
            if gi < low:
                low = gi
                worst = i
        if worst < 0:
            return 0
        active[na] = worst
        na += 1
    return 1


@njit(cache=True)
def _lcp_diagonal(gn, gt, amod, mu):
    """W_jj of the reduced problem; the frictionless value when friction makes it small."""
    d = 0.0
    dn = 0.0
    for l in range(gn.shape[0]):
        d += gn[l] * amod[l] * (gn[l] + mu * gt[l])
        dn += gn[l] * amod[l] * gn[l]
    return dn if d <= 1e-3 * dn else d


@njit(cache=True)
def _lcp(g, mc, eidx, hw, vc, dvc, uc, duc, mu, amod, lam, gnall, gtall, force, iters, tol,
         cand, diag, disk, casing, dq, dg, ub, vt, vn, dvn, ydisk, ycas):
    """Projected Gauss-Seidel for lambda >= 0, w = g + W lambda >= 0, lambda w = 0 with the
    reduced W = G_N diag(a) (G_N + mu G_T)^T, kept in low-rank form through the modal force.

    The sweeps run over a candidate set (first the penetrating blades, whose gradient rows
    are built as they enter); once they converge, one pass over all blades (through the
    gap changes of the current correction, :func:`_gap_changes`) adds any blade the
    correction would make penetrate, and the sweeps resume. force (m,) returns
    sum_j lambda_j (G_N,j + mu G_T,j). Returns 1 if not converged within ``iters`` sweeps.
    """
    nb = g.shape[0]
    m = force.shape[0]
    for j in range(nb):
        lam[j] = 0.0
        cand[j] = g[j] < 0.0
        if cand[j]:
            _rows(j, mc, eidx, hw, vc, dvc, uc, duc, gnall[j], gtall[j])
            diag[j] = _lcp_diagonal(gnall[j], gtall[j], amod, mu)
    for l in range(m):
        force[l] = 0.0
    sweeps = 0
    while sweeps < iters:
        sweeps += 1
        worst = 0.0
        for j in range(nb):
            if not cand[j]:
                continue
            w = g[j]
            for l in range(m):
                w += gnall[j, l] * amod[l] * force[l]
            d = diag[j]
            if d <= 0.0:
                continue
            new = lam[j] - w / d
            if new < 0.0:
                new = 0.0
            delta = new - lam[j]
            if delta != 0.0:
                for l in range(m):
                    force[l] += delta * (gnall[j, l] + mu * gtall[j, l])
                lam[j] = new
            viol = -w if new == 0.0 else abs(w + delta * d)
            if viol > worst:
                worst = viol
        if worst > tol:
            continue
        added = False
        for l in range(m):
            dq[l] = amod[l] * force[l]
        _gap_changes(dq, mc, disk, casing, eidx, hw, dg, ub, vt, vn, dvn, ydisk, ycas)
        for j in range(nb):
            if cand[j]:
                continue
            if g[j] + dg[j] < -tol:
                cand[j] = True
                added = True
                _rows(j, mc, eidx, hw, vc, dvc, uc, duc, gnall[j], gtall[j])
                diag[j] = _lcp_diagonal(gnall[j], gtall[j], amod, mu)
        if not added:
            return 0
    return 1


@njit(cache=True)
def _correct_lagrange(g, eidx, hw, n, nb, mc, fc, fb, vc, dvc, uc, duc, rb, tb, mu, tol, lam,
                      force, fnorm, ffric, audit, active, wmat, rhs, wcol, have, xs, gn, gt):
    """The "lagrange" law: the active-set multipliers (:func:`_lagrange`) and the modal force
    sum_j lambda_j (G_N,j + mu G_T,j) (force), with its normal and friction parts for the
    energy audit. Returns the solver failures (0 or 1)."""
    failures = _lagrange(g, eidx, hw, n, nb, fc, fb, mu, 1.0, lam, active, wmat, rhs, tol,
                         wcol, have, xs)
    m = force.shape[0]
    for l in range(m):
        force[l] = 0.0
    for j in range(nb):
        if lam[j] > 0.0:
            _directions(j, mc, eidx, hw, vc, dvc, uc, duc, rb, tb, gn, gt)
            for l in range(m):
                force[l] += lam[j] * (gn[l] + mu * gt[l])
                if audit:
                    fnorm[l] += lam[j] * gn[l]
                    ffric[l] += lam[j] * mu * gt[l]
    return failures


@njit(cache=True)
def _correct_lcp(g, mc, eidx, hw, vc, dvc, uc, duc, mu, amod, lam, gnall, gtall, force, iters,
                 tol, cand, diag, disk, casing, dq, dg, ub, vt, vn, dvn, ydisk, ycas, fnorm,
                 ffric, audit):
    """The "lcp" law: the reduced complementarity (:func:`_lcp`), the modal force and, for the
    audit, its normal and friction parts. Returns the solver failures (0 or 1)."""
    failures = _lcp(g, mc, eidx, hw, vc, dvc, uc, duc, mu, amod, lam, gnall, gtall, force,
                    iters, tol, cand, diag, disk, casing, dq, dg, ub, vt, vn, dvn, ydisk, ycas)
    if audit:  # the candidates' rows are built: split the force
        for j in range(lam.shape[0]):
            if lam[j] > 0.0:
                for l in range(force.shape[0]):
                    fnorm[l] += lam[j] * gnall[j, l]
                    ffric[l] += lam[j] * mu * gtall[j, l]
    return failures


@njit(cache=True)
def _penalty_force(nb, mc, eidx, hw, vc, dvc, uc, duc, rb, tb, mu, lam, fext, fnorm, ffric,
                   gn, gt):
    """The "penalty" law's force of the current step, lambda_j (G_N,j + mu G_T,j) from the
    multipliers of the previous gaps, added to fext (and its parts to fnorm, ffric)."""
    for j in range(nb):
        if lam[j] > 0.0:
            _directions(j, mc, eidx, hw, vc, dvc, uc, duc, rb, tb, gn, gt)
            for l in range(fext.shape[0]):
                fext[l] += lam[j] * (gn[l] + mu * gt[l])
                fnorm[l] += lam[j] * gn[l]
                ffric[l] += lam[j] * mu * gt[l]


@njit(cache=True)
def integrate(omega, xi, mc, ang0, vc, dvc, uc, duc, theta, rb, tb, disk, casing, rtip, g0,
              mu, omega_rot, h, n_steps, out_every, q0, qm1, pulse, pulse_steps, method, kpen,
              fc, fb, corr, exact_w, bound, div_amp, to_pair, lcp_iters, lcp_tol, t_out, q_out,
              amp_out, gap_out, f_out, energy_out, mode_energy_out):
    """Integrate ``n_steps`` steps; fill the outputs every ``out_every`` steps.

    Parameters
    ----------
    omega, xi : (m,) rad/s and damping ratios, casing modes first (mc of them).
    ang0 : rad, angle of casing point 0; vc, dvc, uc, duc : (n, mc) casing radial and
        tangential values and d/ds at the n equally spaced points (m).
    theta : (N,) rad blade angles; rb, tb : (N, m - mc) radial / tangential tip patterns (m).
    disk, casing : the same fields for the gap pass (:func:`_field`): (synthesis (N, N),
        spectral, radial CSR, tangential CSR) of the tips and (synthesis (n, n), spectral,
        radial value CSR, radial slope CSR) of the casing points.
    rtip : m tip radius; g0 : m clearance; mu : friction; omega_rot : rad/s rotation speed.
    h : s step; n_steps : steps; out_every : steps between outputs.
    q0, qm1 : (m,) state at steps 0 and -1; pulse : (m,) force during the first
        ``pulse_steps`` steps.
    method : 0 lagrange, 1 lcp, 2 penalty; kpen : N/m penalty stiffness.
    fc, fb : (4n, 4n), (2N, 2N) interface flexibility blocks for method 0, already
        multiplied by the correction's factor (m/N): W_ij = c_N,i^T F (c_N,j + mu c_T,j).
    corr : (m,) s^2/kg per mode, the modal response to the contact force of method 0:
        q_{n+1} = q_p + corr * sum_j lambda_j (G_N,j + mu G_T,j) (h^2 for the paper's
        physical correction, the scheme's own a for the basis's exact multipliers).
    exact_w : True when fc, fb are the basis's own S diag(a) S^T (corr = a): W is then the
        integrated model's response and gives the corrected gaps directly.
    bound : (2,) m per unit q, bounds of the casing's and the disk's radial interface
        displacement per unit norm of their coordinates: no blade can touch while
        g0 > bound[0] |q_c| + bound[1] |q_b| (the gaps are then not evaluated).
    div_amp : m, radial amplitude at which the run stops (diverged).
    to_pair : (4, m) output projection to the pair coordinates.
    lcp_iters, lcp_tol : Gauss-Seidel sweeps and tolerance (m) of method 1.
    t_out (k,), q_out (k, 4), amp_out (k, 2), gap_out (k, N), f_out (k, N) : outputs,
        k >= n_steps // out_every + 2 (every out_every steps and the last step); amp_out is
        the largest radial displacement (m) of the casing's interface points and of the
        blade tips; f_out is the contact force averaged over each output interval.
    energy_out : (k, 6) J, the energy audit (ENERGY_NAMES), or (0, 6) not to keep it: at
        output step n the scheme's energy E_{n-1/2} = 1/2 sum (((q_n - q_{n-1})/h)^2 +
        omega^2 q_n q_{n-1}) of the casing's and the disk's modes, and the work done over
        steps 0 .. n-1 by damping (a loss), by the normal contact forces, by friction and by
        the pulse, each step's generalised force times (q_{n+1} - q_{n-1}) / 2. Central
        differences conserve E exactly up to that work: E - E_0 = pulse + normal +
        friction - damping, to round-off.
    mode_energy_out : (k, m) J, each mode's E_{n-1/2} at the outputs, or (0, m).

    Returns a :data:`RunStats`. Each law's correction is a function of its own
    (:func:`_correct_lagrange`, :func:`_correct_lcp`, :func:`_penalty_force`), chosen by
    ``method`` once per contact step. (Compiling a loop per law, with the law a numba literal,
    measured 20 to 37% slower on the paper case, and was left out.)
    """
    m = omega.shape[0]
    nb = theta.shape[0]
    n = vc.shape[0]
    h2 = h * h
    amod = np.empty(m)
    c1 = np.empty(m)
    c2 = np.empty(m)
    for l in range(m):
        amod[l] = 1.0 / (1.0 / h2 + xi[l] * omega[l] / h)
        c1[l] = 2.0 / h2 - omega[l] * omega[l]
        c2[l] = xi[l] * omega[l] / h - 1.0 / h2
    q = q0.copy()
    qp = qm1.copy()
    qn = np.empty(m)
    fext = np.zeros(m)
    eidx = np.zeros(nb, dtype=np.int64)
    hw = np.zeros((nb, 4))
    g = np.empty(nb)
    lam = np.zeros(nb)
    fsum = np.zeros(nb)
    active = np.zeros(nb + 1, dtype=np.int64)
    wmat = np.zeros((nb + 1, nb + 1))
    rhs = np.zeros(nb + 1)
    wcol = np.zeros((nb, nb))
    have = np.zeros(nb, dtype=np.bool_)
    xs = np.zeros(2 * n)
    cand = np.zeros(nb, dtype=np.bool_)
    diag = np.zeros(nb)
    gn = np.empty(m)
    gt = np.empty(m)
    gnall = np.empty((nb, m))
    gtall = np.empty((nb, m))
    for j in range(nb):  # the disk parts of G_N,j and G_T,j are constant
        for l in range(m - mc):
            gnall[j, mc + l] = -rb[j, l]
            gtall[j, mc + l] = -tb[j, l]
    force = np.zeros(m)
    dq = np.zeros(m)
    audit = energy_out.shape[0] > 0
    fnorm = np.zeros(m)  # the contact force's normal and friction parts (audit)
    ffric = np.zeros(m)
    work = np.zeros(4)  # damping loss, normal, friction, pulse
    dg = np.zeros(nb)
    ub = np.zeros(nb)
    vt = np.zeros(nb)
    vn = np.zeros(n)
    dvn = np.zeros(n)
    ydisk = np.zeros(nb)
    ycas = np.zeros(n)
    contact_steps = 0
    blade_steps = 0
    max_pen = 0.0
    max_cas = 0.0
    max_disk = 0.0
    max_lam = 0.0
    failures = 0
    first_failure = -1.0
    status = STATUS_COMPLETED
    n_out = 0
    window = 0
    pen_active = False  # penalty: forces of the current state are non-zero
    steps_done = 0

    for step in range(n_steps + 1):
        t = step * h
        if step % out_every == 0 or step == n_steps:
            # output of the state q at time t
            finite = True
            for l in range(m):
                if not np.isfinite(q[l]):
                    finite = False
            if not finite:
                status = STATUS_NONFINITE
                break
            _gaps(q, t, mc, theta, rtip, ang0, g0, omega_rot, disk, casing, eidx, hw, g, ub,
                  vt, vn, dvn, ydisk, ycas)
            t_out[n_out] = t
            for r in range(4):
                s = 0.0
                for l in range(m):
                    s += to_pair[r, l] * q[l]
                q_out[n_out, r] = s
            amp_d = 0.0
            for j in range(nb):
                gap_out[n_out, j] = g[j]
                f_out[n_out, j] = fsum[j] / window if window > 0 else 0.0
                fsum[j] = 0.0
                if abs(ub[j]) > amp_d:
                    amp_d = abs(ub[j])
            amp_c = 0.0
            for i in range(n):
                if abs(vn[i]) > amp_c:
                    amp_c = abs(vn[i])
            amp_out[n_out, 0] = amp_c
            amp_out[n_out, 1] = amp_d
            if audit:
                ec = 0.0
                ed = 0.0
                for l in range(m):
                    v = (q[l] - qp[l]) / h
                    e = 0.5 * (v * v + omega[l] * omega[l] * q[l] * qp[l])
                    if mode_energy_out.shape[0] > n_out:
                        mode_energy_out[n_out, l] = e
                    if l < mc:
                        ec += e
                    else:
                        ed += e
                energy_out[n_out, 0] = ec
                energy_out[n_out, 1] = ed
                for r in range(4):
                    energy_out[n_out, 2 + r] = work[r]
            window = 0
            n_out += 1
            if amp_c > max_cas:
                max_cas = amp_c
            if amp_d > max_disk:
                max_disk = amp_d
            if amp_c > div_amp or amp_d > div_amp:
                status = STATUS_DIVERGED
                break
        if step == n_steps:
            break
        # external force of step `step`
        for l in range(m):
            fext[l] = pulse[l] if step < pulse_steps else 0.0
        if audit:
            for l in range(m):
                fnorm[l] = 0.0
                ffric[l] = 0.0
        if method == 2 and pen_active:
            _penalty_force(nb, mc, eidx, hw, vc, dvc, uc, duc, rb, tb, mu, lam, fext, fnorm,
                           ffric, gn, gt)
        # 1. prediction
        for l in range(m):
            v = amod[l] * (c1[l] * q[l] + c2[l] * qp[l] + fext[l])
            # flush the decaying high modes to zero before they turn subnormal (arithmetic
            # on subnormals is two orders of magnitude slower; 1e-200 m is no displacement)
            qn[l] = v if abs(v) > _TINY else 0.0
        t1 = t + h
        # 2. gaps, unless no blade can reach the casing
        nc = 0.0
        nd = 0.0
        for l in range(mc):
            nc += qn[l] * qn[l]
        for l in range(mc, m):
            nd += qn[l] * qn[l]
        reach = bound[0] * np.sqrt(nc) + bound[1] * np.sqrt(nd)
        touching = False
        if reach >= g0:
            _gaps(qn, t1, mc, theta, rtip, ang0, g0, omega_rot, disk, casing, eidx, hw, g, ub,
                  vt, vn, dvn, ydisk, ycas)
            if method == 2:
                pen_active = False
                for j in range(nb):
                    lam[j] = kpen * (-g[j]) if g[j] < 0.0 else 0.0
                    if -g[j] > max_pen:
                        max_pen = -g[j]
                    if lam[j] > 0.0:
                        pen_active = True
                        touching = True
            else:
                for j in range(nb):
                    if g[j] < 0.0:
                        touching = True
                        break
        elif method == 2:
            if pen_active:
                for j in range(nb):
                    lam[j] = 0.0
            pen_active = False
        # 3. correction
        if touching and method != 2:
            failed = 0
            if method == 0:
                failed = _correct_lagrange(g, eidx, hw, n, nb, mc, fc, fb, vc, dvc, uc, duc,
                                           rb, tb, mu, 1e-12 * g0, lam, force, fnorm, ffric,
                                           audit, active, wmat, rhs, wcol, have, xs, gn, gt)
            else:
                failed = _correct_lcp(g, mc, eidx, hw, vc, dvc, uc, duc, mu, amod, lam, gnall,
                                      gtall, force, lcp_iters, lcp_tol, cand, diag, disk,
                                      casing, dq, dg, ub, vt, vn, dvn, ydisk, ycas, fnorm,
                                      ffric, audit)
            if failed > 0:
                failures += failed
                if first_failure < 0.0:
                    first_failure = t1
            for l in range(m):
                # lagrange: corr (h^2, the projected physical correction, or a); lcp: a
                b = corr[l] if method == 0 else amod[l]
                dq[l] = b * force[l]
                qn[l] += dq[l]
                if audit:  # the generalised force that moves q by dq is dq / a
                    fnorm[l] *= b / amod[l]
                    ffric[l] *= b / amod[l]
            # the integrated model's gaps after correction (beta frozen), for the statistics:
            # from the cached W columns where W is the integrated model's own response
            # (exact multipliers), else through the modal increment
            if method == 0 and exact_w:
                for j in range(nb):
                    dg[j] = 0.0
                    for i in range(nb):
                        if lam[i] > 0.0:
                            dg[j] += wcol[j, i] * lam[i]
            else:
                _gap_changes(dq, mc, disk, casing, eidx, hw, dg, ub, vt, vn, dvn, ydisk, ycas)
            for j in range(nb):
                if -(g[j] + dg[j]) > max_pen:
                    max_pen = -(g[j] + dg[j])
        if touching:
            contact_steps += 1
            for j in range(nb):
                if lam[j] > 0.0:
                    blade_steps += 1
                    fsum[j] += lam[j]
                    if lam[j] > max_lam:
                        max_lam = lam[j]
            if method != 2:
                for j in range(nb):
                    lam[j] = 0.0
        window += 1
        if audit:
            for l in range(m):
                half = 0.5 * (qn[l] - qp[l])  # (q_{n+1} - q_{n-1}) / 2
                work[0] += 2.0 * xi[l] * omega[l] * (half / h) * half
                work[1] += fnorm[l] * half
                work[2] += ffric[l] * half
                work[3] += (pulse[l] if step < pulse_steps else 0.0) * half
        for l in range(m):
            qp[l] = q[l]
            q[l] = qn[l]
        steps_done = step + 1
    return RunStats(steps_done, status, n_out, contact_steps, blade_steps, max_pen, max_cas,
                    max_disk, max_lam, failures, first_failure)
