"""One run at one rotation speed on a modal interface (orchestration of :mod:`contact.kernel`).

An :class:`Integration` turns a :class:`rom.ModalInterface` and a
:class:`contact.plan.RunPlan` into the compiled loop's named groups (the modes and the
scheme's coefficients, the blade tips and the casing surface, the law, the schedule, the
outputs, one workspace) and integrates the run in one or several stretches
(:meth:`Integration.advance`: a caller that decides the run's length as it goes, such as the
adaptive run length of contact.sweep, continues it where it stopped); :meth:`Integration.run`
gives the :class:`Run` so far. :func:`simulate` integrates a whole plan at once. The plan has
checked the step against the stability limit (contact.plan.make_plan).

Inside, each structure's modes are ordered by the harmonic of the interface points they move
(a cyclic structure's mode is one harmonic there), so that the gap pass reads each harmonic's
modes as one contiguous slice (contact.fields); the outputs do not depend on that order (the
modal energies come back in the interface's).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from contact import kernel
from contact._compile import ensure_cached
from contact.fields import blade_group, casing_group, fourier_synthesis
from contact.laws import LAW_CODES, Law
from contact.plan import RunPlan, contact_bounds, scheme_coefficients, start_state
from rom.interface import ModalInterface, StructureInterface

__all__ = ["STAT_NAMES", "Integration", "Run", "harmonic_order", "lagrange_flexibility",
           "simulate"]

_STATUS = {kernel.STATUS_COMPLETED: "completed", kernel.STATUS_DIVERGED: "diverged",
           kernel.STATUS_NONFINITE: "nonfinite"}
# what a run returns in Run.stats (with step, stability_limit, steps_requested, output_every):
# steps done, status, outputs kept, then the kernel's tallies (contact.kernel.COUNT_NAMES,
# PEAK_NAMES)
STAT_NAMES = ("steps", "status", "outputs", "contact_steps", "blade_contact_steps",
              "max_penetration", "max_amplitude_casing", "max_amplitude_disk",
              "max_multiplier", "solver_failures", "first_solver_failure")


@dataclass(frozen=True)
class Run:
    """What a run returns.

    time : (n,) s; q : (n, 4) pair coordinates; amplitude : (n, 2) m, the largest radial
    displacement of the casing's interface points and of the blade tips; gap, normal_force :
    (n, N) m, N; status : "completed", "diverged" or "nonfinite"; stats : :data:`STAT_NAMES`
    as floats plus ``step`` and ``stability_limit`` (s); energy : (n, 6) J, the energy audit
    (columns ``kernel.ENERGY_NAMES``) when asked for; mode_energy : (n, m) J, each mode's
    energy when asked for; stress : (n, 2) Pa, the casing's and the disk's largest von
    Mises stress at each output, rotation : (n, 2) rad, their largest rotation (NaN at the
    outputs the rows skip, :data:`STRESS_RATE`, and for a structure without rows);
    block_time (B,) s and block_energy (B, m) J: each mode's mean energy over the run's
    blocks of a revolution (sampled at :data:`STRESS_RATE`), block_time the start of each
    block, in the interface's order of modes (contact.energy groups them by nodal diameter),
    block_samples (B,) the samples each holds (the last block of a run is in general a partial one);
    casing_point (n,) m: the radial displacement of the casing's first interface point
    (fixed frame, at ``face.casing.angles[0]``) at each output.
    """

    time: np.ndarray
    q: np.ndarray
    amplitude: np.ndarray
    gap: np.ndarray
    normal_force: np.ndarray
    status: str
    stats: dict = field(default_factory=dict)
    energy: np.ndarray | None = None
    mode_energy: np.ndarray | None = None
    stress: np.ndarray | None = None
    rotation: np.ndarray | None = None
    block_time: np.ndarray | None = None
    block_energy: np.ndarray | None = None
    block_samples: np.ndarray | None = None
    casing_point: np.ndarray | None = None

    def __post_init__(self):
        n = self.time.shape[0]
        if self.q.shape != (n, 4) or self.amplitude.shape != (n, 2) or \
                self.gap.shape[0] != n or self.normal_force.shape != self.gap.shape:
            raise ValueError("Run: inconsistent output shapes")


# Hz at which the stresses and rotations are evaluated (every few outputs: the rows cost as
# much as a step of the full order's no-contact loop); a sinusoid's peak sampled at this rate
# is missed by at most 1 - cos(pi f / rate): 0.4% at the k = 4 casing pair's 140 Hz, 5% at
# 500 Hz (docs/model.md 3.5)
STRESS_RATE = 5000.0

# the outputs of each stretch that a run keeps, in Run's order
_KEPT = ("time", "q", "amplitude", "gap", "force", "energy", "mode_energy", "stress",
         "rotation", "casing_point")


def harmonic_order(values: list[np.ndarray]) -> np.ndarray:
    """(m,) a stable order of a structure's modes by the harmonic of the n equally spaced
    interface points that carries most of their fields ``values`` ((n, m) each)."""
    n = values[0].shape[0]
    synth = fourier_synthesis(n)
    weight = sum((synth.T @ v) ** 2 for v in values)  # (n harmonics' rows, m)
    harmonic = (np.argmax(weight, axis=0) + 1) // 2  # rows 2p - 1, 2p: cos p, sin p
    return np.argsort(harmonic, kind="stable")


def _rows(rows: np.ndarray | None, m: int) -> np.ndarray:
    """The kernel's copy of recovery rows (r, m), transposed: (m, r) contiguous, (m, 0) for
    none."""
    return np.ascontiguousarray((rows if rows is not None else np.zeros((0, m))).T,
                                dtype=float)


def _taken(s: StructureInterface, order: np.ndarray) -> StructureInterface:
    """The structure with its modes in ``order``."""
    cols = {name: getattr(s, name)[:, order] for name in
            ("radial", "tangential", "radial_slope", "tangential_slope", "stress",
             "rotation")
            if getattr(s, name) is not None}
    return replace(s, omega=s.omega[order], damping=s.damping[order],
                   gram=None if s.gram is None else s.gram[np.ix_(order, order)],
                   labels=tuple(s.labels[i] for i in order) if s.labels else s.labels, **cols)


def _modal_factor(s, h: float) -> np.ndarray:
    """(m,) a = 1 / (1/h^2 + xi omega / h): central differences' response of each mode to a
    force."""
    return 1.0 / (1.0 / h**2 + s.damping * s.omega / h)


def lagrange_flexibility(face: ModalInterface, step: float, correction: str,
                         response: np.ndarray | None = None):
    """(F_c, F_b, response, exact) of the "lagrange" law at step h (contact.laws).

    ``correction`` "physical" (the interface blocks of M^-1 in the file: the pair basis of a
    model with a mass matrix): F = h^2 S M^-1 S^T and response h^2, the paper's physical
    correction projected on the modes. "modal": F = S diag(a) S^T and response a, the exact
    multipliers of the integrated model (the scheme's response is diag(a) per mode, so the
    corrected gaps close exactly; docs/model.md 4.2 with [M/h^2 + D/2h]^-1); ``response`` is
    the scheme's a (casing modes first; default central differences'). ``exact``: True for the
    modal one.
    """
    c, d = face.casing, face.disk
    if correction == "physical":
        if c.flexibility is None or d.flexibility is None:
            raise ValueError("the physical lagrange correction needs the interface blocks of "
                             "M^-1 (the pair basis of a model with a mass matrix)")
        h2 = step * step
        return h2 * c.flexibility, h2 * d.flexibility, np.full(face.n_modes, h2), False
    if response is None:
        response = np.concatenate([_modal_factor(c, step), _modal_factor(d, step)])
    ac, ad = response[:c.n_modes], response[c.n_modes:]
    sc, sd = c.sampling(), d.sampling()
    return (sc * ac) @ sc.T, (sd * ad) @ sd.T, response, True


class Integration:
    """A run of ``plan`` on ``face`` in progress (module docstring)."""

    def __init__(self, face: ModalInterface, plan: RunPlan):
        self._given = (face, plan)  # for contact._compile, before the first stretch
        mc = face.casing.n_modes
        order_c = harmonic_order([face.casing.radial, face.casing.radial_slope])
        order_d = harmonic_order([face.disk.radial, face.disk.tangential])
        self.order = np.concatenate([order_c, mc + order_d])
        face = replace(face, casing=_taken(face.casing, order_c),
                       disk=_taken(face.disk, order_d), to_pair=face.to_pair[:, self.order],
                       pulse=np.asarray(face.pulse, dtype=float)[self.order])
        self.face, self.plan = face, plan
        self._to_pair = np.ascontiguousarray(face.to_pair, dtype=float)
        m, h = face.n_modes, plan.step
        omega = np.concatenate([face.casing.omega, face.disk.omega])
        xi = np.concatenate([face.casing.damping, face.disk.damping])
        a, c1, c2, kx, ky = scheme_coefficients(omega, xi, h, plan.scheme)
        self.modes = kernel.Modes(omega=omega, n_casing=mc, amod=a, c1=c1, c2=c2, kx=kx, ky=ky)
        pulse = face.pulse * plan.pulse_amplitude * plan.pulse_scale
        q0 = np.zeros(m) if plan.initial_displacement is None else \
            np.array(plan.initial_displacement, float)[self.order]
        v0 = np.zeros(m) if plan.initial_velocity is None else \
            np.array(plan.initial_velocity, float)[self.order]
        qm1 = start_state(omega, xi, h, plan.scheme, q0, v0, pulse)
        self.blades, self.casing = blade_group(face), casing_group(face)
        self.law = self._law(a)
        self.schedule = kernel.Schedule(
            speed=plan.speed, step=h, first=0, last=0, n_steps=plan.n_steps, pulse=pulse,
            pulse_steps=plan.pulse_steps, bound=contact_bounds(face),
            divergence_amplitude=plan.divergence_amplitude)
        self.work = kernel.workspace(q0, qm1, mc, self.blades, face.casing.n_points)
        self.step = 0  # the step the state is at
        self.end = plan.n_steps  # the run's last step (close() may bring it forward)
        self.status = kernel.STATUS_COMPLETED
        self._outputs: list[tuple] = []
        # the stresses and rotations at the outputs: each structure's rows, each point's
        # running peak
        structures = (face.casing, face.disk)
        self._stress = tuple(_rows(s.stress, s.n_modes) for s in structures)
        self._components = np.array([s.stress_components for s in structures], dtype=np.int64)
        self._stress_peak = np.zeros(sum(0 if s.stress is None else s.stress_angles.size
                                         for s in structures))
        self._rotation = tuple(_rows(s.rotation, s.n_modes) for s in structures)
        self._rotation_peak = np.zeros(sum(a.shape[1] for a in self._rotation))
        self._row_values = np.zeros(max(a.shape[1] for a in self._stress + self._rotation))
        # each mode's energy by blocks of a revolution (whole outputs), for the run's pattern
        revolution = 2 * np.pi / plan.speed if plan.speed > 0 else plan.n_steps * h / 100
        self._block_outputs = max(1, round(revolution / (plan.output_every * h)))
        blocks = plan.n_steps // plan.output_every // self._block_outputs + 2
        self._blocks = np.zeros((blocks, m))
        self._block_samples = np.zeros(blocks, dtype=np.int64)

    def _law(self, a: np.ndarray) -> Law:
        face, plan = self.face, self.plan
        if plan.method == "lagrange":
            fc, fb, response, exact = lagrange_flexibility(face, plan.step, plan.correction,
                                                           a)
        else:
            fc, fb, response, exact = np.zeros((1, 1)), np.zeros((1, 1)), \
                np.zeros(face.n_modes), False
        return Law(code=LAW_CODES[plan.method], friction=plan.friction,
                   clearance=plan.clearance, penalty_stiffness=plan.penalty_stiffness,
                   flex_casing=np.ascontiguousarray(fc), flex_disk=np.ascontiguousarray(fb),
                   response=response, exact=exact, lcp_iterations=plan.lcp_iterations,
                   lcp_tolerance=plan.lcp_tolerance)

    @property
    def finished(self) -> bool:
        """The run reached its last step, or stopped (diverged, non-finite, closed)."""
        return self.step >= self.end or self.status != kernel.STATUS_COMPLETED

    def advance(self, last: int) -> None:
        """Integrate up to step ``last`` (at most the plan's n_steps), unless finished. The
        output of step ``last`` itself, if one is due, is the next stretch's first."""
        if not self.finished:
            self._stretch(min(int(last), self.end))

    def close(self) -> None:
        """End the run at the current step, keeping its output (a run judged long enough)."""
        if not self.finished:
            self.end = self.step
            self._stretch(self.step)

    def _stretch(self, last: int) -> None:
        plan = self.plan
        if self.status != kernel.STATUS_COMPLETED or last < self.step or \
                (last == self.step and last != self.end):
            return
        every = plan.output_every
        final = 1 if last == self.end else 0
        k = (last - 1) // every - (self.step - 1) // every + final + 1  # output steps, at most
        m, nb = self.face.n_modes, self.face.n_blades
        keep = plan.energy or plan.mode_energy
        output = kernel.Output(
            every=every, to_pair=self._to_pair,
            time=np.zeros(k), q=np.zeros((k, 4)), amplitude=np.zeros((k, 2)),
            gap=np.zeros((k, nb)), force=np.zeros((k, nb)),
            energy=np.zeros((k if keep else 0, len(kernel.ENERGY_NAMES))),
            mode_energy=np.zeros((k if plan.mode_energy else 0, m)), stress=np.zeros((k, 2)),
            stress_every=max(1, round(1.0 / (plan.output_every * plan.step * STRESS_RATE))),
            stress_casing=self._stress[0], stress_disk=self._stress[1],
            stress_components=self._components, stress_peak=self._stress_peak,
            rotation=np.zeros((k, 2)), rotation_casing=self._rotation[0],
            rotation_disk=self._rotation[1], rotation_peak=self._rotation_peak,
            energy_blocks=self._blocks,
            block_samples=self._block_samples, block_outputs=self._block_outputs,
            casing_point=np.zeros(k), row_values=self._row_values)
        schedule = self.schedule._replace(first=self.step, last=last, n_steps=self.end)
        args = (self.modes, self.blades, self.casing, self.law, schedule, output, self.work)
        if self._given is not None:  # the loop numba caches, in every process alike
            ensure_cached(*self._given, args)
            self._given = None
        status, n_out, reached = kernel.integrate(*args)
        self.status, self.step = int(status), int(reached)
        self._outputs.append(tuple(getattr(output, name)[:n_out] for name in _KEPT))

    def run(self) -> Run:
        """The run so far."""
        plan = self.plan
        cols = [np.concatenate(parts) for parts in zip(*self._outputs, strict=True)] if \
            self._outputs else [np.zeros((0,) + a.shape[1:]) for a in self._empty()]
        self._outputs = [tuple(cols)] if self._outputs else []  # joined once: a run judged
        # as it goes (contact.sweep.settle) copies each stretch's outputs once, not per call
        time, q, amplitude, gap, force, energy, mode_energy, stress, rotation, casing_point = \
            cols
        st = self.work.state
        info = {"steps": float(self.step), "status": float(self.status),
                "outputs": float(time.shape[0])}
        info.update({name: float(v) for name, v in zip(kernel.COUNT_NAMES, st.counts,
                                                       strict=True)
                     if name in STAT_NAMES})
        info.update({name: float(v) for name, v in zip(kernel.PEAK_NAMES, st.peaks,
                                                       strict=True)})
        info = {name: info[name] for name in STAT_NAMES}
        info.update(step=float(plan.step), stability_limit=plan.stability_limit,
                    steps_requested=plan.n_steps, output_every=plan.output_every)
        info.update(self._stress_stats())
        keep = plan.energy or plan.mode_energy
        if plan.mode_energy:  # back to the interface's order of modes
            back = np.empty_like(mode_energy)
            back[:, self.order] = mode_energy
            mode_energy = back
        done = self._block_samples > 0
        blocks = np.empty((int(done.sum()), self.face.n_modes))
        blocks[:, self.order] = self._blocks[done] / self._block_samples[done, None]
        block_time = np.flatnonzero(done) * (self._block_outputs * plan.output_every *
                                             plan.step)
        return Run(time=time, q=q, amplitude=amplitude, gap=gap, normal_force=force,
                   status=_STATUS[self.status], stats=info,
                   energy=energy if keep else None,
                   mode_energy=mode_energy if plan.mode_energy else None,
                   stress=np.where([a.shape[1] > 0 for a in self._stress], stress, np.nan),
                   rotation=np.where([a.shape[1] > 0 for a in self._rotation], rotation,
                                     np.nan),
                   block_time=block_time, block_energy=blocks,
                   block_samples=self._block_samples[done].copy(), casing_point=casing_point)

    def _stress_stats(self) -> dict:
        """The largest von Mises stress (Pa) and rotation (rad) of each structure at the
        outputs and where: the point's angle (deg; the casing's fixed frame, the disk's
        rotating frame) and, for the stress, its radius (m) where the model gives it (no
        entry for a structure without rows)."""
        out = {}
        for what, peaks in (("stress", self._stress_peak), ("rotation", self._rotation_peak)):
            first = 0
            for s in (self.face.casing, self.face.disk):
                angles = getattr(s, f"{what}_angles")
                p = 0 if angles is None else angles.size
                if p:
                    peak = peaks[first:first + p]
                    at = int(np.argmax(peak))
                    out[f"max_{what}_{s.name}"] = float(peak[at])
                    out[f"max_{what}_{s.name}_at"] = float(np.degrees(angles[at]))
                    radii = getattr(s, f"{what}_radii", None)
                    if radii is not None:
                        out[f"max_{what}_{s.name}_radius"] = float(radii[at])
                first += p
        return out

    def _empty(self):
        m, nb = self.face.n_modes, self.face.n_blades
        return (np.zeros(0), np.zeros((0, 4)), np.zeros((0, 2)), np.zeros((0, nb)),
                np.zeros((0, nb)), np.zeros((0, len(kernel.ENERGY_NAMES))), np.zeros((0, m)),
                np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))


def simulate(face: ModalInterface, plan: RunPlan) -> Run:
    """Integrate the contact dynamics of ``plan`` (contact.plan) on ``face``'s m modes
    (casing first), in one stretch."""
    run = Integration(face, plan)
    run.advance(plan.n_steps)
    return run.run()
