"""What one run is: its settings, the numbers derived from them, and the run plan.

:class:`RunSettings` holds a sweep's settings (the case's contact, excitation, time and study
keys; their defaults live in the case schema only, ``modalrub.schema``). :func:`plan_run`
derives, once per speed, what the integrator needs (:class:`RunPlan`): the step, the duration,
the pulse, the step and output counts, the contact law and its variant. Every derived number
has one function, with the reason beside it:

- :func:`scheme_coefficients`: each mode's two-step recurrence (contact.kernel): central
  differences, or the exact propagator of the damped mode;
- :func:`stability_limit`: central differences' limit h < 2 / omega_max of what is integrated
  (for the penalty law omega_max includes its contact stiffness); the exact propagator has
  none (its step is the accuracy bound's);
- :func:`passage_step`: the accuracy bound T_pass / steps_per_passage, T_pass = 2 pi / (N Omega)
  the blade passing period, over which a blade crosses about one casing element;
- :func:`time_step`: the step of a run when ``step`` = 0: h = min(safety * 2 / omega_max,
  T_pass / steps_per_passage) (the exact propagator: T_pass / steps_per_passage);
- :func:`run_duration`: ``duration`` s, or ``revolutions`` * 2 pi / Omega;
- :func:`pulse_amplitude`: when ``pulse_amplitude`` = 0, the constant modal force F on q_c1
  whose free (undamped) response after the pulse of length tau reaches ``pulse_reach`` times
  the clearance at the casing's peak: alpha_c 2 (F / omega_c^2) |sin(omega_c tau / 2)| =
  reach g0, alpha_c the casing's radial pattern peak per unit coordinate;
- :func:`lagrange_correction`: which variant of the ``lagrange`` law a basis takes.

Only numpy here: the schema's run-size checks use these functions without compiling a kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rom.interface import ModalInterface

__all__ = ["CORRECTIONS", "ENSEMBLE_MEMBERS", "METHODS", "RunPlan", "RunSettings", "SCHEMES",
           "SchemeUnfit", "StepTooLarge", "base_steps", "contact_bounds", "gap_gradients",
           "hermite_weights", "lagrange_correction", "make_plan", "passage_step", "plan_run",
           "pulse_amplitude", "run_duration", "scheme_coefficients", "stability_limit",
           "start_state", "time_step"]

ENSEMBLE_MEMBERS = 5
"""Runs of a speed's kick ensemble (study.kick = "ensemble", contact.sweep.KickEnsemble)."""

METHODS = ("lagrange", "lcp", "penalty")
"""The contact treatments (contact.kernel): an active-set solve of the multipliers, the same
complementarity in the reduced space by projected Gauss-Seidel, a penalty law."""

SCHEMES = ("central", "exact")
"""The time schemes of each mode (contact.kernel): central differences, or the exact
propagator of the damped mode."""

CORRECTIONS = ("physical", "modal")
"""The variants of the ``lagrange`` law: the paper's physical-coordinate correction projected on
the modes (h^2 S M^-1 S^T: the pair basis of a model that gives its mass matrix), or the
basis's own exact multipliers (S diag(a) S^T: every other basis)."""


class SchemeUnfit(ValueError):
    """The time scheme asked for cannot integrate this basis or law (the message says why)."""


class StepTooLarge(ValueError):
    """The time step exceeds the explicit stability limit."""


def hermite_weights(s):
    """The casing's surface rule: cubic Hermite weights at s in [0, 1] of (value e, slope e,
    value e + 1, slope e + 1), H1 = 1 - 3s^2 + 2s^3, H2 = s - 2s^2 + s^3, H3 = 3s^2 - 2s^3,
    H4 = -s^2 + s^3 (rom.interface); the compiled loop's rule (contact.fields) is this one."""
    s2 = s * s
    s3 = s2 * s
    return 1.0 - 3.0 * s2 + 2.0 * s3, s - 2.0 * s2 + s3, 3.0 * s2 - 2.0 * s3, -s2 + s3


@dataclass(frozen=True)
class RunSettings:
    """Everything of a sweep's runs but the speed (SI units; the case keys of the same names,
    whose defaults and ranges are the schema's).

    clearance : m, gap at rest g0; friction : Coulomb coefficient mu; method : one of
    :data:`METHODS`; penalty_stiffness : N/m; lcp_iterations : the Gauss-Seidel cap;
    step : s (0: derived, :func:`time_step`); safety : fraction of the stability limit;
    steps_per_passage : steps per blade passage at most; revolutions, duration : the run's
    length (duration > 0 overrides); output_rate : Hz; pulse_amplitude : N (0: derived from
    pulse_reach, clearances); pulse_duration : s; divergence_amplitude : m; model : the
    structural model's name (recorded with the results); scheme : one of :data:`SCHEMES`;
    max_extension : the multiple of its length a run may go on to until its class settles
    (contact.sweep.run_speed; 1: a fixed length).
    """

    clearance: float
    friction: float
    method: str
    penalty_stiffness: float
    lcp_iterations: int
    step: float
    safety: float
    steps_per_passage: int
    revolutions: float
    duration: float
    output_rate: float
    pulse_amplitude: float
    pulse_reach: float
    pulse_duration: float
    divergence_amplitude: float
    model: str
    scheme: str
    max_extension: float

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"RunSettings: unknown method {self.method!r}")
        if self.scheme not in SCHEMES:
            raise ValueError(f"RunSettings: unknown scheme {self.scheme!r}")
        if self.lcp_iterations < 1:
            raise ValueError("RunSettings: lcp_iterations must be >= 1")
        if not self.max_extension >= 1:
            raise ValueError("RunSettings: max_extension must be >= 1")
        if self.step < 0 or self.duration < 0 or self.pulse_amplitude < 0:
            raise ValueError("RunSettings: step, duration and pulse_amplitude must be >= 0")


@dataclass(frozen=True)
class RunPlan:
    """One run at one speed, every number derived (:func:`make_plan`, :func:`plan_run`).

    speed : rad/s (counter-clockwise > 0); step : s; duration : s; n_steps : steps;
    output_every : steps between outputs; clearance : m; friction : mu; method : one of
    :data:`METHODS`; correction : one of :data:`CORRECTIONS` (the ``lagrange`` law's variant;
    ``None`` for the other laws); penalty_stiffness : N/m; lcp_iterations, lcp_tolerance (m):
    the Gauss-Seidel cap and tolerance; pulse_amplitude : N, the constant modal force on q_c1
    along ``face.pulse``; pulse_duration : s; pulse_steps : steps it lasts; pulse_scale : its
    force's factor (1, or 2 tau / h for a pulse shorter than half a step, applied at step 0
    with its impulse kept); divergence_amplitude : m; stability_limit : s;
    initial_displacement, initial_velocity : (m,) the state at t = 0 (None: rest);
    energy, mode_energy : keep the energy audit and each mode's energy at the outputs;
    scheme : one of :data:`SCHEMES`.
    """

    speed: float
    step: float
    duration: float
    n_steps: int
    output_every: int
    clearance: float
    friction: float
    method: str
    correction: str | None
    penalty_stiffness: float
    lcp_iterations: int
    lcp_tolerance: float
    pulse_amplitude: float
    pulse_duration: float
    pulse_steps: int
    pulse_scale: float
    divergence_amplitude: float
    stability_limit: float
    initial_displacement: np.ndarray | None = None
    initial_velocity: np.ndarray | None = None
    energy: bool = False
    mode_energy: bool = False
    scheme: str = "central"

    @property
    def n_outputs(self) -> int:
        """Output samples the run keeps at most (every ``output_every`` steps and the last)."""
        return self.n_steps // self.output_every + 2


def scheme_coefficients(omega: np.ndarray, xi: np.ndarray, h: float, scheme: str):
    """(a, c1, c2, kx, ky) (m,) of each mode's recurrence q_p = a (c1 q_n + c2 q_{n-1} + f)
    at step h (contact.kernel), with kx + ky = 1/a the central-difference form's 1/h_e^2 and
    xi omega / h_e (the energy audit's).

    "central": a = 1 / (1/h^2 + xi omega / h), c1 = 2/h^2 - omega^2, c2 = xi omega/h - 1/h^2.
    "exact": the damped mode's free recurrence q_{n+1} = A q_n + B q_{n-1} with
    A = 2 e cos(omega_d h), B = -e^2, e = exp(-xi omega h), omega_d = omega sqrt(1 - xi^2),
    and a = (1 - A - B) / omega^2 so that a constant force is exact too; 1 - A - B is written
    (1 - e)^2 + 4 e sin^2(omega_d h / 2), free of cancellation at small omega h.
    """
    if scheme == "central":
        h2 = h * h
        return (1.0 / (1.0 / h2 + xi * omega / h), 2.0 / h2 - omega * omega,
                xi * omega / h - 1.0 / h2, np.full(omega.shape, 1.0 / h2), xi * omega / h)
    if scheme != "exact":
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    sigma = xi * omega
    e = np.exp(-sigma * h)
    wd = omega * np.sqrt(1.0 - xi * xi)
    a = (np.expm1(-sigma * h) ** 2 + 4.0 * e * np.sin(0.5 * wd * h) ** 2) / omega**2
    big_a, big_b = 2.0 * e * np.cos(wd * h), -e * e
    return a, big_a / a, big_b / a, (1.0 + e * e) / (2.0 * a), (1.0 - e * e) / (2.0 * a)


def start_state(omega, xi, h, scheme, q0, v0, f0):
    """q_{-1} (m,) for a run from (q0, v0) under the force f0 of its first step.

    "central": Taylor's q0 - h v0 + h^2/2 a0 (second order). "exact": the free motion's
    value at -h, plus the force's share that makes q_1 the exact response to a constant f0
    from rest.
    """
    if scheme == "central":
        a0 = f0 - 2 * xi * omega * v0 - omega**2 * q0
        return q0 - h * v0 + 0.5 * h**2 * a0
    sigma = xi * omega
    wd = omega * np.sqrt(1.0 - xi * xi)
    e = np.exp(-sigma * h)
    free = (q0 * np.cos(wd * h) - (v0 + sigma * q0) / wd * np.sin(wd * h)) / e
    a = scheme_coefficients(omega, xi, h, "exact")[0]
    # the response at h to a constant unit force from rest: (1 - e (cos + sigma/wd sin)) / w^2
    forced = (-np.expm1(-sigma * h) + 2.0 * e * np.sin(0.5 * wd * h) ** 2
              - e * sigma / wd * np.sin(wd * h)) / omega**2
    return free + (a - forced) / (e * e) * f0


def stability_limit(face: ModalInterface, *, method: str, penalty_stiffness: float,
                    scheme: str = "central") -> float:
    """The largest stable step (s) of what is integrated: 2 / omega_max for central
    differences, none (inf) for the exact propagator.

    For the penalty law omega_max^2 is the largest eigenvalue of diag(omega^2) + k_p G^T G
    with every blade in contact (G the (N, m) gap gradients), over 16 positions of the
    blades within one blade spacing: an upper estimate of the law's stiffening (the penalty
    law runs with central differences only).
    """
    if scheme == "exact":
        return math.inf
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    top = float(omega.max()) ** 2
    if method == "penalty":
        spacing = 2 * np.pi / face.n_blades
        for offset in np.linspace(0.0, spacing, 16, endpoint=False):
            g = gap_gradients(face, offset)
            stiff = np.diag(omega**2) + penalty_stiffness * g.T @ g
            top = max(top, float(np.linalg.eigvalsh(stiff).max()))
    return 2.0 / math.sqrt(top) if top > 0 else math.inf


def _weights(s) -> np.ndarray:
    """(..., 4) the surface rule at the local coordinates s."""
    return np.stack(hermite_weights(np.asarray(s, dtype=float)), axis=-1)


def gap_gradients(face: ModalInterface, offset: float) -> np.ndarray:
    """(N, m) gap gradients G_N,j with the blades at theta_j + offset, at rest."""
    c, d = face.casing, face.disk
    n = c.n_points
    x = ((d.angles + offset - c.angles[0]) / (2 * np.pi)) % 1.0 * n
    e = np.minimum(np.floor(x).astype(int), n - 1)
    s = x - e
    e1 = (e + 1) % n
    w = _weights(s)
    cas = (w[:, 0, None] * c.radial[e] + w[:, 1, None] * c.radial_slope[e]
           + w[:, 2, None] * c.radial[e1] + w[:, 3, None] * c.radial_slope[e1])
    return np.hstack([cas, -d.radial])


def contact_bounds(face: ModalInterface, samples: int = 256) -> np.ndarray:
    """(2,) m: largest radial interface displacement per unit norm of the casing's and of
    the disk's modal coordinates (casing: over the Hermite interpolant, sampled on
    ``samples`` points per element, with a 1% margin)."""
    c = face.casing
    vc, dvc = np.ascontiguousarray(c.radial), np.ascontiguousarray(c.radial_slope)
    w = _weights(np.linspace(0.0, 1.0, samples))
    nxt = np.roll(np.arange(vc.shape[0]), -1)
    vals = (w[:, None, 0, None] * vc[None] + w[:, None, 1, None] * dvc[None]
            + w[:, None, 2, None] * vc[nxt][None] + w[:, None, 3, None] * dvc[nxt][None])
    casing = float(np.sqrt((vals**2).sum(axis=-1)).max()) * 1.01
    disk = float(np.sqrt((face.disk.radial**2).sum(axis=1)).max()) * 1.01
    return np.array([casing, disk])


def passage_step(n_blades: int, speed: float, steps_per_passage: int) -> float:
    """s: the blade passing period 2 pi / (N Omega) over ``steps_per_passage``."""
    return 2 * math.pi / (n_blades * speed) / steps_per_passage


def time_step(face: ModalInterface, settings: RunSettings, speed: float) -> float:
    """The time step at ``speed`` (module docstring); ``step`` > 0 is returned as given."""
    if settings.step > 0:
        return settings.step
    limit = stability_limit(face, method=settings.method,
                            penalty_stiffness=settings.penalty_stiffness,
                            scheme=settings.scheme)
    return min(settings.safety * limit,
               passage_step(face.n_blades, speed, settings.steps_per_passage))


def run_duration(revolutions: float, duration: float, speed: float) -> float:
    """s: ``duration`` when > 0, else ``revolutions`` rotor revolutions at ``speed``."""
    return duration if duration > 0 else revolutions * 2 * math.pi / speed


def base_steps(plan: RunPlan, settings: RunSettings) -> int:
    """The steps of a run's requested length (revolutions or duration), at most its plan's:
    :func:`plan_run`'s plan may go on to ``max_extension`` times that."""
    base = run_duration(settings.revolutions, settings.duration, plan.speed)
    return min(plan.n_steps, int(math.ceil(base / plan.step - 1e-9)))


def pulse_amplitude(face: ModalInterface, settings: RunSettings) -> float:
    """The pulse amplitude (N) on q_c1 (module docstring); a given one is returned as is."""
    if settings.pulse_amplitude > 0:
        return settings.pulse_amplitude
    omega = float(face.pair_omega[0])
    alpha = float(face.pair_alpha[0])
    tau = settings.pulse_duration
    gain = 2 * abs(math.sin(omega * tau / 2)) / omega**2
    return settings.pulse_reach * settings.clearance / (alpha * gain)


def lagrange_correction(face: ModalInterface) -> str:
    """The ``lagrange`` law's variant for this interface (:data:`CORRECTIONS`): "physical"
    where the file holds both structures' interface blocks of M^-1 (the pair basis of a model
    with a mass matrix: the paper's correction), else "modal" (the basis's own multipliers)."""
    physical = face.casing.flexibility is not None and face.disk.flexibility is not None
    return "physical" if physical else "modal"


def make_plan(face: ModalInterface, *, speed: float, clearance: float, friction: float,
              method: str, step: float, duration: float, output_rate: float,
              pulse_amplitude: float, pulse_duration: float, divergence_amplitude: float,
              penalty_stiffness: float = 1e8, initial_displacement: np.ndarray | None = None,
              initial_velocity: np.ndarray | None = None, lcp_iterations: int = 200,
              lcp_tolerance: float | None = None, energy: bool = False,
              mode_energy: bool = False, allow_unstable: bool = False,
              scheme: str = "central") -> RunPlan:
    """A run plan from explicit values (checked; ValueError for an impossible one).

    The step is refused (:class:`StepTooLarge`) at or above :func:`stability_limit` unless
    ``allow_unstable`` (studies of where the scheme fails, bench/atlas.py). The outputs come
    every round(1 / (output_rate h)) steps (at least 1); the pulse lasts the nearest whole
    number of steps, and one shorter than half a step would be lost: it is then applied at
    step 0 alone with its impulse F tau kept (the scheme with its second-order start gives a
    force of step 0 half a step's weight: 2 F tau / h). ``lcp_tolerance`` defaults to 1e-9
    clearance; the other parameters are :class:`RunPlan`'s.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    if scheme == "exact" and method == "penalty":
        raise SchemeUnfit("the penalty law runs with central differences only (its contact "
                         "stiffness is explicit: scheme = 'central')")
    if scheme == "exact" and method == "lagrange" and lagrange_correction(face) == "physical":
        raise SchemeUnfit("the paper's physical correction (the pair basis of a model with a "
                         "mass matrix) projects h^2 M^-1 C lambda, the central scheme's "
                         "response: scheme = 'central', or the lcp law")
    if scheme == "exact":
        omega = np.concatenate([face.casing.omega, face.disk.omega])
        xi = np.concatenate([face.casing.damping, face.disk.damping])
        if not (np.all(omega > 0) and np.all(xi < 1)):
            raise SchemeUnfit("the exact propagator is that of an underdamped mode: every "
                             "mode needs omega > 0 and a damping ratio below 1 "
                             f"(found omega {omega.min():.3g} rad/s, xi up to {xi.max():.3g})")
    for name, value in (("step", step), ("duration", duration), ("output_rate", output_rate),
                        ("clearance", clearance), ("divergence_amplitude",
                                                   divergence_amplitude)):
        if not (value > 0 and math.isfinite(value)):
            raise ValueError(f"{name} must be positive and finite, got {value}")
    if not (speed >= 0 and math.isfinite(speed)):
        # the friction directions assume the counter-clockwise rotation of docs/model.md
        raise ValueError(f"speed must be >= 0 and finite (counter-clockwise rotation), got "
                         f"{speed}")
    limit = stability_limit(face, method=method, penalty_stiffness=penalty_stiffness,
                            scheme=scheme)
    if step >= limit and not allow_unstable:
        raise StepTooLarge(f"time step {step:.4g} s is above the explicit stability limit "
                           f"2/omega_max = {limit:.4g} s of the {method} model "
                           f"(omega_max = {2 / limit:.4g} rad/s)")
    pulse_steps = int(round(pulse_duration / step))
    scale = 1.0
    if pulse_steps == 0:
        pulse_steps, scale = 1, 2.0 * pulse_duration / step
    return RunPlan(
        speed=float(speed), step=float(step), duration=float(duration),
        n_steps=int(math.ceil(duration / step - 1e-9)),
        output_every=max(1, int(round(1.0 / (output_rate * step)))),
        clearance=float(clearance), friction=float(friction), method=method,
        correction=lagrange_correction(face) if method == "lagrange" else None,
        penalty_stiffness=float(penalty_stiffness), lcp_iterations=int(lcp_iterations),
        lcp_tolerance=float(1e-9 * clearance if lcp_tolerance is None else lcp_tolerance),
        pulse_amplitude=float(pulse_amplitude), pulse_duration=float(pulse_duration),
        pulse_steps=pulse_steps, pulse_scale=scale,
        divergence_amplitude=float(divergence_amplitude), stability_limit=float(limit),
        initial_displacement=initial_displacement, initial_velocity=initial_velocity,
        energy=energy, mode_energy=mode_energy, scheme=scheme)


def plan_run(face: ModalInterface, settings: RunSettings, speed: float, *,
             step: float | None = None, allow_unstable: bool = False) -> RunPlan:
    """The plan of one run of a sweep at ``speed`` (rad/s): the derived step (or ``step``),
    duration and pulse (module docstring). Its duration is the longest the run may take, its
    length times ``settings.max_extension`` (:func:`base_steps`: where it is first judged)."""
    return make_plan(
        face, speed=speed, clearance=settings.clearance, friction=settings.friction,
        method=settings.method,
        step=step if step is not None else time_step(face, settings, speed),
        duration=settings.max_extension * run_duration(settings.revolutions, settings.duration,
                                                       speed),
        output_rate=settings.output_rate, pulse_amplitude=pulse_amplitude(face, settings),
        pulse_duration=settings.pulse_duration,
        divergence_amplitude=settings.divergence_amplitude,
        penalty_stiffness=settings.penalty_stiffness,
        lcp_iterations=settings.lcp_iterations, allow_unstable=allow_unstable,
        scheme=settings.scheme)
