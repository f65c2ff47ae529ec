"""The compiled time loop: an explicit two-step scheme in modal coordinates with contact.

Equations (docs/model.md 4.2-4.3), for the m = m_c + m_b modal coordinates q (casing first):

    q'' + diag(2 xi omega) q' + diag(omega^2) q = f(t) + sum_j lambda_j (G_N,j + mu G_T,j)

Each mode advances by a two-step recurrence written in central-difference form,

    prediction   q_p = a * (c1 q_n + c2 q_{n-1} + f_n)
    correction   q_{n+1} = q_p + b * sum_j lambda_j (G_N,j + mu G_T,j)

whose per-mode coefficients (:data:`Modes`) are the scheme's (contact.plan.scheme_coefficients):
central differences, a = 1 / (1/h^2 + xi omega / h), c1 = 2/h^2 - omega^2,
c2 = xi omega / h - 1/h^2, stable for h < 2 / omega_max; or the exact propagator of each
damped mode, a = (1 - 2 e cos(omega_d h) + e^2) / omega^2, c1 = 2 e cos(omega_d h) / a,
c2 = -e^2 / a (e = exp(-xi omega h)), exact for the free modes and for a constant force at any
step. Both are central differences with a per-mode step h_e and damping rate: 1/h_e^2 = kx,
xi omega / h_e = ky (kx + ky = 1/a), which is what the energy audit reads.

b = a for the reduced-space treatments and, for "lagrange", b = ``law.response``: h^2 for the
paper's physical correction (the projection P^T M of h^2 M^-1 C lambda, docs/model.md 4.2 with
[M/h^2]^-1: the physical damping beyond the retained modes is not known), or a where the
multipliers are the basis's own (exact for what is integrated).

G_N,j is the gradient of blade j's gap g_j = g0 + v_c(beta_j) - u_b^j with respect to q
(contact.fields), G_T,j the sliding-friction direction (casing part: the tangential casing
patterns at beta_j, pushing the casing forward; disk part: minus the tangential tip
pattern, braking the blade). The multipliers come from one of three laws (contact.laws).

:func:`integrate` takes a few named groups: the modes, the blade tips and the casing surface
(contact.fields), the law (contact.laws.Law), the schedule (:data:`Schedule`: which steps this
call covers), the outputs (:data:`Output`) and one workspace made by :func:`workspace`, which
also holds the state (q_n, q_{n-1}, the run's counts and peaks): a run may be integrated in
several calls, each continuing where the last stopped. No I/O, no Python per step; all
outputs go into preallocated arrays.

How it is compiled. Every function of the loop (here, contact.fields, contact.laws) is
compiled without reference counting (numba's ``_nrt=False``): the arrays belong to the caller
for the whole call and nothing in the loop allocates one (numba refuses to compile an
allocation there), while counting would take and drop a reference, two atomic operations, at
each access to a group's array and at each view. The calls of every step and output (the gap
pass, the record, the "lagrange" law and the modal force) are inlined into the loop
(``inline="always"``), and take its floating-point flags; the rarer ones ("lcp", "penalty")
stay calls. Measured on the full order in sustained contact, reference counting was a fifth
of the time, and half of it on the two-mode pair (docs/contact.md 6).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from contact.fields import Probe, gap_changes, gaps
from contact.laws import (
    LAGRANGE,
    PENALTY,
    Active,
    Forces,
    Sweeps,
    correct_lagrange,
    correct_lcp,
    penalty_force,
)

__all__ = ["COUNT_NAMES", "ENERGY_NAMES", "Modes", "Output", "PEAK_NAMES", "STATUS_COMPLETED",
           "STATUS_DIVERGED", "STATUS_NONFINITE", "Schedule", "State", "Workspace",
           "integrate", "workspace"]

STATUS_COMPLETED, STATUS_DIVERGED, STATUS_NONFINITE = 0, 1, 2
_TINY = 1e-200
# a run's tallies, kept in the state so that a run integrated in several calls adds them up:
# steps with contact, blade-steps with contact, solver failures (contact steps whose solver
# hit its iteration cap or met a singular system: the correction applied there is not a
# solution), steps since the last output, whether the penalty law's forces are on
COUNT_NAMES = ("contact_steps", "blade_contact_steps", "solver_failures", "window",
               "penalty_on")
# largest penetration after correction (m), largest radial amplitudes (m), largest
# multiplier (N), the time of the first solver failure (s; -1 when there is none)
PEAK_NAMES = ("max_penetration", "max_amplitude_casing", "max_amplitude_disk",
              "max_multiplier", "first_solver_failure")
ENERGY_NAMES = ("energy_casing", "energy_disk", "damping_loss", "normal_work", "friction_work",
                "pulse_work")

Modes = namedtuple("Modes", ("omega", "n_casing", "amod", "c1", "c2", "kx", "ky"))
"""omega (m,) rad/s, casing modes first (n_casing of them); amod, c1, c2, kx, ky (m,): the
scheme's coefficients (module docstring)."""

Schedule = namedtuple("Schedule", ("speed", "step", "first", "last", "n_steps", "pulse",
                                   "pulse_steps", "bound", "divergence_amplitude"))
"""speed : rad/s; step : s; this call integrates from step ``first`` (the state in the
workspace is q_first) to step ``last`` of a run of ``n_steps``; pulse : (m,) force during the
run's first ``pulse_steps`` steps; bound : (2,) m per unit q, bounds of the casing's and the
disk's radial interface displacement per unit norm of their coordinates (no blade can touch
while g0 > bound[0] |q_c| + bound[1] |q_b|: the gaps are then not evaluated);
divergence_amplitude : m, the radial amplitude at which the run stops (diverged)."""

Output = namedtuple("Output", ("every", "to_pair", "time", "q", "amplitude", "gap", "force",
                               "energy", "mode_energy", "stress", "stress_every",
                               "stress_casing", "stress_disk", "stress_components",
                               "stress_peak", "rotation", "rotation_casing",
                               "rotation_disk", "rotation_peak",
                               "energy_blocks", "block_samples", "block_outputs",
                               "casing_point", "row_values"))
"""every : steps between outputs (at the run's steps 0, every, 2 every, ... and its last step,
each in the call that reaches it first); to_pair : (4, m) projection to the pair coordinates;
time (k,), q (k, 4), amplitude (k, 2), gap (k, N), force (k, N): this call's outputs, k at
least the output steps it covers; amplitude is the largest radial displacement (m) of the
casing's interface points and of the blade tips; force is the contact force averaged over
each output interval; energy : (k, 6) J, the energy audit (:data:`ENERGY_NAMES`), or (0, 6)
not to keep it: at output step n the scheme's energy E_{n-1/2} = 1/2 sum (kx (q_n -
q_{n-1})^2 + omega^2 q_n q_{n-1}) of the casing's and the disk's modes, and the work done over
steps 0 .. n-1 by damping (a loss, 2 ky ((q_{n+1} - q_{n-1}) / 2)^2 per step), by the normal
contact forces, by friction and by the pulse, each step's generalised force times
(q_{n+1} - q_{n-1}) / 2. The scheme conserves E exactly up to that work:
E - E_0 = pulse + normal + friction - damping, to round-off. mode_energy : (k, m) J, each
mode's E_{n-1/2} at the outputs, or (0, m). stress (k, 2): Pa, the largest von Mises stress
of the casing's and of the disk's stress points at every ``stress_every``-th output of the
call (NaN at the others; 0 without stress rows); stress_casing (m_c, r_c), stress_disk (m_d,
r_d): Pa per unit modal coordinate, the stress rows of the structures' P_c and P_d points,
transposed (rom.interface.StructureInterface.stress; (m_c, 0), (m_d, 0) for none),
stress_components
(2,) int: the rows per point of each (1: uniaxial, its von Mises stress |s|; 3: plane stress,
sqrt(s_xx^2 - s_xx s_yy + s_yy^2 + 3 s_xy^2)); stress_peak (P_c + P_d,): the largest von
Mises stress of each point at the outputs so far, raised in place (the run's, across calls).
rotation (k, 2), rotation_casing (m_c, p_c), rotation_disk (m_d, p_d), rotation_peak
(p_c + p_d,): the same for the rotation rows (rad; one row per point, |value|); row_values
(at least the most rows of the four) scratch for their values.
energy_blocks (B, m) J, block_samples (B,): each mode's energy
E_{n-1/2} summed, and the samples counted, over the run's blocks of ``block_outputs``
outputs (block b holds the run's outputs b * block_outputs .. (b + 1) * block_outputs - 1,
sampled at every ``stress_every``-th output of the run), added to in place across calls;
(0, m) and (0,) not to keep them. casing_point (k,) m: the radial displacement of the
casing's first interface point (at casing.angle0, fixed frame) at the outputs."""

State = namedtuple("State", ("q", "qp", "qn", "fsum", "work", "counts", "peaks"))
"""q, qp, qn (m,): q_n, q_{n-1} and the next state; fsum (N,) the contact forces summed over
the current output interval; work (4,) the audit's damping, normal, friction and pulse work;
counts (int, :data:`COUNT_NAMES`) and peaks (:data:`PEAK_NAMES`) the run's tallies."""

Workspace = namedtuple("Workspace", ("state", "probe", "forces", "active", "sweeps"))
"""The loop's state (:data:`State`) and scratch: the gap pass's (contact.fields.Probe), the
forces' (contact.laws.Forces) and each law's (contact.laws.Active, contact.laws.Sweeps)."""


def workspace(q0: np.ndarray, qm1: np.ndarray, n_casing: int, blades, n_points: int):
    """The loop's state (q = q0, qp = q_{-1}, no tallies) and scratch arrays
    (:data:`Workspace`) for m = q0.size modes, ``n_casing`` of them the casing's, the blade
    tips ``blades`` (contact.fields.Blades) and ``n_points`` casing points."""
    m = q0.shape[0]
    nb = blades.angles.shape[0]
    n = n_points
    gnall = np.empty((nb, m))
    gtall = np.empty((nb, m))
    gnall[:, n_casing:] = -blades.dirs[0]
    gtall[:, n_casing:] = -blades.dirs[1]
    peaks = np.zeros(len(PEAK_NAMES))
    peaks[PEAK_NAMES.index("first_solver_failure")] = -1.0
    return Workspace(
        state=State(q=q0.copy(), qp=qm1.copy(), qn=np.empty(m), fsum=np.zeros(nb),
                    work=np.zeros(4), counts=np.zeros(len(COUNT_NAMES), dtype=np.int64),
                    peaks=peaks),
        probe=Probe(eidx=np.zeros(nb, dtype=np.int64), hw=np.zeros((nb, 4)), g=np.empty(nb),
                    ub=np.zeros(nb), vt=np.zeros(nb), ydisk=np.zeros((2, nb)),
                    vn=np.zeros(n), dvn=np.zeros(n), ycas=np.zeros((2, n))),
        forces=Forces(lam=np.zeros(nb), force=np.zeros(m), fnorm=np.zeros(m),
                      ffric=np.zeros(m), fext=np.zeros(m), dq=np.zeros(m), dg=np.zeros(nb)),
        active=Active(active=np.zeros(nb + 1, dtype=np.int64),
                      wmat=np.zeros((nb + 1, nb + 1)), rhs=np.zeros(nb + 1),
                      wcol=np.zeros((nb, nb)), have=np.zeros(nb, dtype=np.bool_),
                      xs=np.zeros(2 * n)),
        sweeps=Sweeps(cand=np.zeros(nb, dtype=np.bool_), diag=np.zeros(nb), gnall=gnall,
                      gtall=gtall))


@njit(cache=True, _nrt=False, fastmath={"reassoc", "contract", "nsz"}, inline="always")
def _stress_rows(rows_t, components, q, first, peak, at, values):
    """The von Mises values of the points whose ``components`` rows each (1: |s|; 3: plane
    stress s_xx, s_yy, s_xy) are rows @ q[first:first + m_s], from the rows transposed,
    ``rows_t`` (m_s, r): each raises peak[at + p]; returns the largest (0 without rows).
    ``values`` (r or more,) is scratch. The rows are summed mode by mode over all rows at
    once (each mode's column contiguous: the loop vectorises however few the modes), and
    reassociated: what they feed is only these peaks, not the state."""
    r = rows_t.shape[1]
    if r == 0:
        return 0.0
    vals = values
    for i in range(r):
        vals[i] = 0.0
    for l in range(rows_t.shape[0]):
        ql = q[first + l]
        if ql != 0.0:
            for i in range(r):
                vals[i] += rows_t[l, i] * ql
    top = 0.0
    for p in range(r // max(components, 1)):
        if components == 3:
            sxx, syy, sxy = vals[3 * p], vals[3 * p + 1], vals[3 * p + 2]
            s = np.sqrt(sxx * sxx - sxx * syy + syy * syy + 3.0 * sxy * sxy)
        else:
            s = abs(vals[p])
        if s > peak[at + p]:
            peak[at + p] = s
        if s > top:
            top = s
    return top


@njit(cache=True, _nrt=False, inline="always")
def _record(k, index, t, window, modes, q, qp, state, probe, output):
    """Output sample k of the call, the run's output ``index``, of the state q_n = q,
    q_{n-1} = qp at time t from the probe's gaps and fields (the pair coordinates, the
    largest radial displacements, the force averaged over the last ``window`` steps, the
    energy audit, the stress peaks, the modes' energy by block); returns the (casing, disk)
    amplitudes."""
    fsum = state.fsum
    g, ub, vn = probe.g, probe.ub, probe.vn
    omega, kx, mc = modes.omega, modes.kx, modes.n_casing
    m = q.shape[0]
    output.time[k] = t
    to_pair = output.to_pair
    for r in range(4):
        s = 0.0
        for l in range(m):
            s += to_pair[r, l] * q[l]
        output.q[k, r] = s
    if k % output.stress_every == 0:  # the rows cost (r_c m_c + r_d m_d): not every output
        cc, cd = output.stress_components[0], output.stress_components[1]
        pc = output.stress_casing.shape[1] // max(cc, 1)
        vals = output.row_values
        output.stress[k, 0] = _stress_rows(output.stress_casing, cc, q, 0,
                                           output.stress_peak, 0, vals)
        output.stress[k, 1] = _stress_rows(output.stress_disk, cd, q, mc,
                                           output.stress_peak, pc, vals)
        rc = output.rotation_casing.shape[1]
        output.rotation[k, 0] = _stress_rows(output.rotation_casing, 1, q, 0,
                                             output.rotation_peak, 0, vals)
        output.rotation[k, 1] = _stress_rows(output.rotation_disk, 1, q, mc,
                                             output.rotation_peak, rc, vals)
    else:
        for i in range(2):
            output.stress[k, i] = np.nan
            output.rotation[k, i] = np.nan
    blocks = output.energy_blocks
    b = index // output.block_outputs
    if index % output.stress_every == 0 and b < blocks.shape[0]:  # the run's, not the call's
        for l in range(m):
            d = q[l] - qp[l]
            blocks[b, l] += 0.5 * (kx[l] * d * d + omega[l] * omega[l] * q[l] * qp[l])
        output.block_samples[b] += 1
    amp_d = 0.0
    for j in range(g.shape[0]):
        output.gap[k, j] = g[j]
        output.force[k, j] = fsum[j] / window if window > 0 else 0.0
        fsum[j] = 0.0
        if abs(ub[j]) > amp_d:
            amp_d = abs(ub[j])
    output.casing_point[k] = vn[0]
    amp_c = 0.0
    for i in range(vn.shape[0]):
        if abs(vn[i]) > amp_c:
            amp_c = abs(vn[i])
    output.amplitude[k, 0] = amp_c
    output.amplitude[k, 1] = amp_d
    energy = output.energy
    if energy.shape[0] > 0:
        ec = 0.0
        ed = 0.0
        for l in range(m):
            d = q[l] - qp[l]
            e = 0.5 * (kx[l] * d * d + omega[l] * omega[l] * q[l] * qp[l])
            if output.mode_energy.shape[0] > k:
                output.mode_energy[k, l] = e
            if l < mc:
                ec += e
            else:
                ed += e
        energy[k, 0] = ec
        energy[k, 1] = ed
        for r in range(4):
            energy[k, 2 + r] = state.work[r]
    return amp_c, amp_d


# integrate's floating-point flags: reassociation (the norms and the audit's sums vectorise),
# contractions and reciprocals, but not the assumption that values are finite (a non-finite
# state must be seen and stop the run)
_FAST = {"nsz", "arcp", "contract", "reassoc"}


@njit(cache=True, _nrt=False, fastmath=_FAST)
def integrate(modes, blades, casing, law, schedule, output, work):
    """Integrate steps ``schedule.first`` .. ``schedule.last`` from the state in ``work``;
    fill ``output`` at the output steps they reach (module docstring; the groups' fields:
    :data:`Modes`, contact.fields.Blades and Casing, contact.laws.Law, :data:`Schedule`,
    :data:`Output`, :data:`Workspace`).

    Returns (status, outputs written, the step reached); the tallies are in
    ``work.state.counts`` and ``peaks``. Each law's correction is a function of its own
    (contact.laws), chosen by ``law.code`` once per contact step. The groups are taken apart
    once, here: a compiled call's cost grows with the arrays it is passed, so each call in the
    loop gets the parts it reads.
    """
    mc, amod, c1, c2, ky = modes.n_casing, modes.amod, modes.c1, modes.c2, modes.ky
    theta, rtip, dfields, bdirs = blades.angles, blades.radius, blades.fields, blades.dirs
    ang0, cfields, cdirs = casing.angle0, casing.fields, casing.dirs
    h, first, last, n_steps = schedule.step, schedule.first, schedule.last, schedule.n_steps
    pulse, pulse_steps = schedule.pulse, schedule.pulse_steps
    speed, bound, div_amp = schedule.speed, schedule.bound, schedule.divergence_amplitude
    out_every = output.every
    g0, kpen, mu, method, response = law.clearance, law.penalty_stiffness, law.friction, \
        law.code, law.response
    exact_w = law.exact
    state, probe, forces, active, sweeps = work.state, work.probe, work.forces, work.active, \
        work.sweeps
    q, qp, qn, fsum, acc, counts, peaks = state.q, state.qp, state.qn, state.fsum, \
        state.work, state.counts, state.peaks
    g = probe.g
    lam, force, fnorm, ffric, fext, dq, dg = forces.lam, forces.force, forces.fnorm, \
        forces.ffric, forces.fext, forces.dq, forces.dg
    wcol, act = active.wcol, active.active
    m = q.shape[0]
    nb = g.shape[0]
    # the correction's response: lagrange's own (h^2, the projected physical correction, or
    # a), lcp's a
    resp = response if method == LAGRANGE else amod
    audit = output.energy.shape[0] > 0
    contact_steps, blade_steps, failures, window = counts[0], counts[1], counts[2], counts[3]
    pen_active = counts[4] != 0  # penalty: forces of the current state are non-zero
    max_pen, max_cas, max_disk, max_lam, first_failure = peaks[0], peaks[1], peaks[2], \
        peaks[3], peaks[4]
    status = STATUS_COMPLETED
    n_out = 0
    step = first

    while True:
        t = step * h
        if (step % out_every == 0 or step == n_steps) and (step < last or last == n_steps):
            finite = True
            for l in range(m):
                if not np.isfinite(q[l]):
                    finite = False
            if not finite:
                status = STATUS_NONFINITE
                break
            gaps(q, t, mc, g0, speed, theta, rtip, ang0, dfields, cfields, probe)
            # the run's output index: steps 0, every, 2 every, ..., then the last step
            amp_c, amp_d = _record(n_out, (step + out_every - 1) // out_every, t, window,
                                   modes, q, qp, state, probe, output)
            window = 0
            n_out += 1
            if amp_c > max_cas:
                max_cas = amp_c
            if amp_d > max_disk:
                max_disk = amp_d
            if amp_c > div_amp or amp_d > div_amp:
                status = STATUS_DIVERGED
                break
        if step == last:
            break
        on = step < pulse_steps
        if audit:
            for l in range(m):
                fnorm[l] = 0.0
                ffric[l] = 0.0
        if method == PENALTY:
            for l in range(m):
                fext[l] = 0.0
            if pen_active:
                penalty_force(mc, mu, probe, cdirs, bdirs, forces)
        # 1. prediction; the decaying high modes flushed to zero before they turn subnormal
        # (arithmetic on subnormals is two orders of magnitude slower; 1e-200 m is no
        # displacement)
        if on:
            for l in range(m):
                v = amod[l] * (c1[l] * q[l] + c2[l] * qp[l] + fext[l] + pulse[l])
                qn[l] = v if abs(v) > _TINY else 0.0
        else:
            for l in range(m):
                v = amod[l] * (c1[l] * q[l] + c2[l] * qp[l] + fext[l])
                qn[l] = v if abs(v) > _TINY else 0.0
        qn_casing, qn_disk = qn[:mc], qn[mc:]  # views: loops from 0 (non-negative indices)
        nc = 0.0
        for l in range(qn_casing.shape[0]):
            nc += qn_casing[l] * qn_casing[l]
        nd = 0.0
        for l in range(qn_disk.shape[0]):
            nd += qn_disk[l] * qn_disk[l]
        t1 = t + h
        # 2. gaps, unless no blade can reach the casing
        touching = False
        if bound[0] * np.sqrt(nc) + bound[1] * np.sqrt(nd) >= g0:
            gaps(qn, t1, mc, g0, speed, theta, rtip, ang0, dfields, cfields, probe)
            if method == PENALTY:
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
        elif method == PENALTY:
            if pen_active:
                for j in range(nb):
                    lam[j] = 0.0
            pen_active = False
        # 3. correction
        if touching and method != PENALTY:
            if method == LAGRANGE:
                failed = correct_lagrange(mc, law, probe, cdirs, bdirs, forces, active, audit)
            else:
                failed = correct_lcp(mc, amod, law, probe, dfields, cfields, cdirs, forces,
                                     sweeps, audit)
            if failed > 0:
                failures += failed
                if first_failure < 0.0:
                    first_failure = t1
            for l in range(m):
                d = resp[l] * force[l]
                dq[l] = d
                qn[l] += d
            if audit:  # the generalised force that moves q by dq is dq / a
                for l in range(m):
                    fnorm[l] *= resp[l] / amod[l]
                    ffric[l] *= resp[l] / amod[l]
            # the integrated model's gaps after correction (beta frozen), for the statistics:
            # from the cached W columns where W is the integrated model's own response
            # (exact multipliers), else through the modal increment
            if method == LAGRANGE and exact_w:
                na = 0
                for i in range(nb):
                    if lam[i] > 0.0:
                        act[na] = i
                        na += 1
                for j in range(nb):
                    s = 0.0
                    for a in range(na):
                        s += wcol[j, act[a]] * lam[act[a]]
                    dg[j] = s
            else:
                gap_changes(dq, mc, dfields, cfields, probe, dg)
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
            if method != PENALTY:
                for j in range(nb):
                    lam[j] = 0.0
        window += 1
        if audit:
            loss = 0.0
            normal = 0.0
            friction = 0.0
            pulsed = 0.0
            for l in range(m):
                half = 0.5 * (qn[l] - qp[l])  # (q_{n+1} - q_{n-1}) / 2
                loss += 2.0 * ky[l] * half * half
                normal += fnorm[l] * half
                friction += ffric[l] * half
                pulsed += (pulse[l] if on else 0.0) * half
            acc[0] += loss
            acc[1] += normal
            acc[2] += friction
            acc[3] += pulsed
        q, qp, qn = qn, q, qp  # the three buffers turn: no copy
        step += 1
    # q_n and q_{n-1} back into the state's own arrays: each step turned (q, q_{n-1}, next)
    # from the buffers (A, B, C) to (C, A, B)
    turns = (step - first) % 3
    a, b, c = state.q, state.qp, state.qn
    if turns == 1:  # q_n in C, q_{n-1} in A
        for l in range(m):
            b[l] = a[l]
            a[l] = c[l]
    elif turns == 2:  # q_n in B, q_{n-1} in C
        for l in range(m):
            a[l] = b[l]
            b[l] = c[l]
    counts[0], counts[1], counts[2], counts[3] = contact_steps, blade_steps, failures, window
    counts[4] = 1 if pen_active else 0
    peaks[0], peaks[1], peaks[2], peaks[3], peaks[4] = max_pen, max_cas, max_disk, max_lam, \
        first_failure
    return status, n_out, step
