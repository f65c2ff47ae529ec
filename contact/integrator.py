"""One run at one rotation speed on a modal interface (orchestration of :mod:`contact.kernel`).

:func:`simulate` turns a :class:`rom.ModalInterface` and a :class:`contact.plan.RunPlan` into
the compiled loop's named groups (the modes and the scheme's coefficients, the blade tips and
the casing surface, the law, the schedule, the outputs, one workspace), runs the loop and
returns a :class:`Run`. The plan has checked the step against the explicit stability limit
(contact.plan.make_plan).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from contact import kernel
from contact.fields import blade_group, casing_group
from contact.laws import LAW_CODES, Law
from contact.plan import RunPlan, contact_bounds
from rom.interface import ModalInterface

__all__ = ["Run", "lagrange_flexibility", "simulate"]

_STATUS = {kernel.STATUS_COMPLETED: "completed", kernel.STATUS_DIVERGED: "diverged",
           kernel.STATUS_NONFINITE: "nonfinite"}


@dataclass(frozen=True)
class Run:
    """What one call of :func:`simulate` returns.

    time : (n,) s; q : (n, 4) pair coordinates; amplitude : (n, 2) m, the largest radial
    displacement of the casing's interface points and of the blade tips; gap, normal_force :
    (n, N) m, N; status : "completed", "diverged" or "nonfinite"; stats : kernel statistics
    (``kernel.RunStats`` as floats) plus ``step`` and ``stability_limit`` (s);
    energy : (n, 6) J, the energy audit (columns ``kernel.ENERGY_NAMES``) when asked for;
    mode_energy : (n, m) J, each mode's energy when asked for.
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

    def __post_init__(self):
        n = self.time.shape[0]
        if self.q.shape != (n, 4) or self.amplitude.shape != (n, 2) or \
                self.gap.shape[0] != n or self.normal_force.shape != self.gap.shape:
            raise ValueError("Run: inconsistent output shapes")


def _modal_factor(s, h: float) -> np.ndarray:
    """(m,) a = 1 / (1/h^2 + xi omega / h): the scheme's response of each mode to a force."""
    return 1.0 / (1.0 / h**2 + s.damping * s.omega / h)


def lagrange_flexibility(face: ModalInterface, step: float, correction: str):
    """(F_c, F_b, response, exact) of the "lagrange" law at step h (contact.laws).

    ``correction`` "physical" (the interface blocks of M^-1 in the file: the pair basis of a
    model with a mass matrix): F = h^2 S M^-1 S^T and response h^2, the paper's physical
    correction projected on the modes. "modal": F = S diag(a) S^T and response a, the exact
    multipliers of the integrated model (the explicit scheme's response is diag(a) per mode,
    so the corrected gaps close exactly; docs/model.md 4.2 with [M/h^2 + D/2h]^-1). ``exact``:
    True for the modal one.
    """
    c, d = face.casing, face.disk
    if correction == "physical":
        if c.flexibility is None or d.flexibility is None:
            raise ValueError("the physical lagrange correction needs the interface blocks of "
                             "M^-1 (the pair basis of a model with a mass matrix)")
        h2 = step * step
        return h2 * c.flexibility, h2 * d.flexibility, np.full(face.n_modes, h2), False
    ac, ad = _modal_factor(c, step), _modal_factor(d, step)
    sc, sd = c.sampling(), d.sampling()
    return (sc * ac) @ sc.T, (sd * ad) @ sd.T, np.concatenate([ac, ad]), True


def _modes(face: ModalInterface, h: float) -> kernel.Modes:
    """The modes and the central-difference coefficients of each (kernel.Modes)."""
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    xi = np.concatenate([face.casing.damping, face.disk.damping])
    h2 = h * h
    return kernel.Modes(omega=omega, xi=xi, n_casing=face.casing.n_modes,
                        amod=1.0 / (1.0 / h2 + xi * omega / h), c1=2.0 / h2 - omega * omega,
                        c2=xi * omega / h - 1.0 / h2)


def _law(face: ModalInterface, plan: RunPlan) -> Law:
    if plan.method == "lagrange":
        fc, fb, response, exact = lagrange_flexibility(face, plan.step, plan.correction)
    else:
        fc, fb, response, exact = np.zeros((1, 1)), np.zeros((1, 1)), \
            np.zeros(face.n_modes), False
    return Law(code=LAW_CODES[plan.method], friction=plan.friction, clearance=plan.clearance,
               penalty_stiffness=plan.penalty_stiffness, flex_casing=np.ascontiguousarray(fc),
               flex_disk=np.ascontiguousarray(fb), response=response, exact=exact,
               lcp_iterations=plan.lcp_iterations, lcp_tolerance=plan.lcp_tolerance)


def simulate(face: ModalInterface, plan: RunPlan) -> Run:
    """Integrate the contact dynamics of ``plan`` (contact.plan) on ``face``'s m modes
    (casing first)."""
    m = face.n_modes
    h = plan.step
    modes = _modes(face, h)
    pulse = np.asarray(face.pulse, dtype=float) * plan.pulse_amplitude * plan.pulse_scale
    q0 = np.zeros(m) if plan.initial_displacement is None else \
        np.array(plan.initial_displacement, float)
    v0 = np.zeros(m) if plan.initial_velocity is None else \
        np.array(plan.initial_velocity, float)
    # q_{-1} from Taylor: q0 - h v0 + h^2/2 a0 (second-order start)
    a0 = pulse - 2 * modes.xi * modes.omega * v0 - modes.omega**2 * q0
    qm1 = q0 - h * v0 + 0.5 * h**2 * a0
    blades, casing = blade_group(face), casing_group(face)
    n_out, nb = plan.n_outputs, face.n_blades
    keep = plan.energy or plan.mode_energy
    output = kernel.Output(
        every=plan.output_every, to_pair=np.ascontiguousarray(face.to_pair, dtype=float),
        time=np.zeros(n_out), q=np.zeros((n_out, 4)), amplitude=np.zeros((n_out, 2)),
        gap=np.zeros((n_out, nb)), force=np.zeros((n_out, nb)),
        energy=np.zeros((n_out if keep else 0, len(kernel.ENERGY_NAMES))),
        mode_energy=np.zeros((n_out if plan.mode_energy else 0, m)))
    schedule = kernel.Schedule(speed=plan.speed, step=h, n_steps=plan.n_steps, pulse=pulse,
                               pulse_steps=plan.pulse_steps, bound=contact_bounds(face),
                               divergence_amplitude=plan.divergence_amplitude)
    work = kernel.workspace(q0, qm1, face.casing.n_modes, blades, face.casing.n_points)
    stats = kernel.integrate(modes, blades, casing, _law(face, plan), schedule, output, work)
    info = {name: float(v) for name, v in stats._asdict().items()}
    k = int(info["outputs"])
    info.update(step=float(h), stability_limit=plan.stability_limit,
                steps_requested=plan.n_steps, output_every=plan.output_every)
    return Run(time=output.time[:k], q=output.q[:k], amplitude=output.amplitude[:k],
               gap=output.gap[:k], normal_force=output.force[:k],
               status=_STATUS[int(info["status"])], stats=info,
               energy=output.energy[:k] if keep else None,
               mode_energy=output.mode_energy[:k] if plan.mode_energy else None)
