"""The contact laws of the compiled loop: the multipliers lambda >= 0 (N, force) of one step.

Each law sees the step's gaps and stored elements (the probe, contact.fields) and returns
the modal force sum_j lambda_j (G_N,j + mu G_T,j) in ``forces.force`` (and its normal and
friction parts for the energy audit), with ``forces.lam`` holding the multipliers
(:data:`Forces`; each law's own scratch: :data:`Active`, :data:`Sweeps`):

- "lagrange" (:func:`correct_lagrange`): W_ij = c_N,i^T F (c_N,j + mu c_T,j) from an interface
  flexibility F (``law.flex_casing``, ``law.flex_disk``), W_AA lambda_A = -g_A on the active
  set A, which starts with the penetrating blades, drops a blade with lambda < 0 and adds one
  that the correction would make penetrate. F = h^2 S M^-1 S^T is the paper's physical
  correction, projected on the modes; F = S diag(a) S^T (S the basis sampled at the
  interface) gives the exact multipliers of the integrated model, the same problem as "lcp"
  solved directly (the bases with many modes).
- "lcp" (:func:`correct_lcp`): the same complementarity in the reduced space,
  W = G_N diag(a) (G_N + mu G_T)^T (rank <= m < N), solved by projected Gauss-Seidel over all
  blades: the reduced model's gaps after correction are >= 0 with lambda g = 0, to the
  tolerance ``law.lcp_tolerance``.
- "penalty" (:func:`penalty_force`): lambda_j = k_p max(-g_j, 0) from the state q_n, applied as
  a force of step n.

The ``Law`` group (:data:`Law`) holds the law's code (:data:`LAW_CODES`), the friction
coefficient, the clearance (m), the penalty stiffness (N/m), F's casing (4n, 4n) and disk
(2N, 2N) blocks (m/N), the modal response ``response`` (m,) of the correction (s^2/kg: h^2 for
the physical correction, the scheme's own a for the exact multipliers), ``exact`` (F is the
integrated model's own response), the Gauss-Seidel cap and tolerance (m).
"""

from __future__ import annotations

from collections import namedtuple

from numba import njit

from contact.fields import add_directions, casing_rows, gap_changes
from contact.plan import METHODS

__all__ = ["Active", "Forces", "LAW_CODES", "Law", "Sweeps", "correct_lagrange",
           "correct_lcp", "penalty_force"]

LAW_CODES = {name: code for code, name in enumerate(METHODS)}
LAGRANGE, LCP, PENALTY = (LAW_CODES[name] for name in ("lagrange", "lcp", "penalty"))

Law = namedtuple("Law", ("code", "friction", "clearance", "penalty_stiffness", "flex_casing",
                         "flex_disk", "response", "exact", "lcp_iterations", "lcp_tolerance"))
Forces = namedtuple("Forces", ("lam", "force", "fnorm", "ffric", "fext", "dq", "dg"))
"""lam (N,) the multipliers; force, fnorm, ffric (m,) the contact force and its normal and
friction parts; fext (m,) the penalty law's force of the step; dq (m,) the correction; dg (N,)
gap changes."""
Active = namedtuple("Active", ("active", "wmat", "rhs", "wcol", "have", "xs"))
"""The "lagrange" law's scratch: the active set (N + 1,), W_AA and its right side, W's cached
columns (N, N) and which are cached (N,), xs (2n,) a column's scratch."""
Sweeps = namedtuple("Sweeps", ("cand", "diag", "gnall", "gtall"))
"""The "lcp" law's scratch: the candidates (N,), W's diagonal (N,), the gradient rows (N, m)
(their disk parts set once: they do not change)."""


@njit(cache=True, _nrt=False, inline="always")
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


@njit(cache=True, _nrt=False, inline="always")
def _column(j, fc, fb, mu, eidx, hw, scratch, n, nb):
    """Cache column j of W (all rows) in scratch.wcol[:, j] (an :data:`Active`), from F's
    blocks fc, fb and blade j's stored element and weights (eidx, hw).

    scratch.xs (2n,): x = F_rows (c_N,j + mu c_T,j) over the casing's radial value and
    slope rows (F symmetric: its rows of blade j's dofs are read contiguously); then
    W_ij = c_N,i . x + the disk part (c_N = -1 on radial dof i, c_T = -1 on tangential dof j).
    """
    have = scratch.have
    if have[j]:
        return
    x, wcol = scratch.xs, scratch.wcol
    e = eidx[j]
    e1 = e + 1 if e + 1 < n else 0
    # the four rows (value and slope at e and e + 1) of the radial and of the tangential
    # dofs, in one pass (rows as views: a contiguous, vectorised loop)
    h0, h1, h2, h3 = hw[j, 0], hw[j, 1], hw[j, 2], hw[j, 3]
    r0, r1, r2, r3 = fc[e], fc[n + e], fc[e1], fc[n + e1]
    s0, s1, s2, s3 = fc[2 * n + e], fc[3 * n + e], fc[2 * n + e1], fc[3 * n + e1]
    xv = x[:2 * n]
    for r in range(xv.shape[0]):
        xv[r] = (h0 * (r0[r] + mu * s0[r]) + h1 * (r1[r] + mu * s1[r])
                 + h2 * (r2[r] + mu * s2[r]) + h3 * (r3[r] + mu * s3[r]))
    for i in range(nb):
        ei = eidx[i]
        ei1 = ei + 1 if ei + 1 < n else 0
        w = (hw[i, 0] * x[ei] + hw[i, 1] * x[n + ei] + hw[i, 2] * x[ei1]
             + hw[i, 3] * x[n + ei1])
        wcol[i, j] = w + fb[j, i] + mu * fb[nb + j, i]
    have[j] = True


@njit(cache=True, _nrt=False, inline="always")
def _lagrange(g, eidx, hw, fc, fb, mu, lam, scratch, n, tol):
    """Active-set solve of W_AA lambda_A = -g_A with lambda >= 0 and no new penetration.

    Columns of W are computed once per step, when their blade first enters the active set.
    Returns the number of solver failures (0 or 1). lam (N,) is overwritten.
    """
    active, wmat, rhs, wcol, have = scratch.active, scratch.wmat, scratch.rhs, \
        scratch.wcol, scratch.have
    nb = g.shape[0]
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
            _column(active[b], fc, fb, mu, eidx, hw, scratch, n, nb)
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


@njit(cache=True, _nrt=False)
def _lcp_diagonal(gn, gt, amod, mu):
    """W_jj of the reduced problem; the frictionless value when friction makes it small."""
    d = 0.0
    dn = 0.0
    for l in range(gn.shape[0]):
        d += gn[l] * amod[l] * (gn[l] + mu * gt[l])
        dn += gn[l] * amod[l] * gn[l]
    return dn if d <= 1e-3 * dn else d


@njit(cache=True, _nrt=False)
def _lcp(mc, amod, mu, iters, tol, probe, disk_fields, casing_fields, casing_dirs, forces,
         sweeps):
    """Projected Gauss-Seidel for lambda >= 0, w = g + W lambda >= 0, lambda w = 0 with the
    reduced W = G_N diag(a) (G_N + mu G_T)^T, kept in low-rank form through the modal force.

    The sweeps run over a candidate set (first the penetrating blades, whose gradient rows
    are built as they enter); once they converge, one pass over all blades (through the
    gap changes of the current correction, contact.fields.gap_changes) adds any blade the
    correction would make penetrate, and the sweeps resume. forces.force (m,) returns
    sum_j lambda_j (G_N,j + mu G_T,j). Returns 1 if not converged within the cap.
    """
    g, eidx, hw = probe.g, probe.eidx, probe.hw
    lam, force, dq, dg = forces.lam, forces.force, forces.dq, forces.dg
    cand, diag, gnall, gtall = sweeps.cand, sweeps.diag, sweeps.gnall, sweeps.gtall
    nb = g.shape[0]
    m = force.shape[0]
    for j in range(nb):
        lam[j] = 0.0
        cand[j] = g[j] < 0.0
        if cand[j]:
            casing_rows(j, mc, eidx, hw, casing_dirs, gnall[j], gtall[j])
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
        gap_changes(dq, mc, disk_fields, casing_fields, probe, dg)
        for j in range(nb):
            if cand[j]:
                continue
            if g[j] + dg[j] < -tol:
                cand[j] = True
                added = True
                casing_rows(j, mc, eidx, hw, casing_dirs, gnall[j], gtall[j])
                diag[j] = _lcp_diagonal(gnall[j], gtall[j], amod, mu)
        if not added:
            return 0
    return 1


@njit(cache=True, _nrt=False, inline="always")
def correct_lagrange(mc, law, probe, casing_dirs, blade_dirs, forces, scratch, audit):
    """The "lagrange" law: the active-set multipliers (:func:`_lagrange`) and the modal force
    sum_j lambda_j (G_N,j + mu G_T,j) (forces.force), with its normal and friction parts for
    the energy audit. Returns the solver failures (0 or 1)."""
    eidx, hw = probe.eidx, probe.hw
    n = casing_dirs[0].shape[0]
    lam, force, fnorm, ffric = forces.lam, forces.force, forces.fnorm, forces.ffric
    mu = law.friction
    failures = _lagrange(probe.g, eidx, hw, law.flex_casing, law.flex_disk, mu, lam, scratch,
                         n, 1e-12 * law.clearance)
    for l in range(force.shape[0]):
        force[l] = 0.0
    for j in range(lam.shape[0]):
        if lam[j] > 0.0:
            add_directions(j, mc, eidx, hw, casing_dirs, blade_dirs, lam[j], lam[j] * mu,
                           force)
            if audit:
                add_directions(j, mc, eidx, hw, casing_dirs, blade_dirs, lam[j], 0.0, fnorm)
                add_directions(j, mc, eidx, hw, casing_dirs, blade_dirs, 0.0, lam[j] * mu,
                               ffric)
    return failures


@njit(cache=True, _nrt=False)
def correct_lcp(mc, amod, law, probe, disk_fields, casing_fields, casing_dirs, forces, sweeps,
                audit):
    """The "lcp" law: the reduced complementarity (:func:`_lcp`), the modal force and, for the
    audit, its normal and friction parts. Returns the solver failures (0 or 1)."""
    mu = law.friction
    failures = _lcp(mc, amod, mu, law.lcp_iterations, law.lcp_tolerance, probe, disk_fields,
                    casing_fields, casing_dirs, forces, sweeps)
    if audit:  # the candidates' rows are built: split the force
        lam, force, fnorm, ffric = forces.lam, forces.force, forces.fnorm, forces.ffric
        gnall, gtall = sweeps.gnall, sweeps.gtall
        for j in range(lam.shape[0]):
            if lam[j] > 0.0:
                for l in range(force.shape[0]):
                    fnorm[l] += lam[j] * gnall[j, l]
                    ffric[l] += lam[j] * mu * gtall[j, l]
    return failures


@njit(cache=True, _nrt=False)
def penalty_force(mc, mu, probe, casing_dirs, blade_dirs, forces):
    """The "penalty" law's force of the current step, lambda_j (G_N,j + mu G_T,j) from the
    multipliers of the previous gaps, added to forces.fext (and its parts to fnorm, ffric)."""
    lam, fext, fnorm, ffric = forces.lam, forces.fext, forces.fnorm, forces.ffric
    eidx, hw = probe.eidx, probe.hw
    for j in range(lam.shape[0]):
        if lam[j] > 0.0:
            add_directions(j, mc, eidx, hw, casing_dirs, blade_dirs, lam[j], lam[j] * mu, fext)
            add_directions(j, mc, eidx, hw, casing_dirs, blade_dirs, lam[j], 0.0, fnorm)
            add_directions(j, mc, eidx, hw, casing_dirs, blade_dirs, 0.0, lam[j] * mu, ffric)
