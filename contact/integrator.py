"""One run at one rotation speed on a modal interface (orchestration of :mod:`contact.kernel`).

:func:`simulate` checks its inputs, derives the arrays the compiled loop needs from a
:class:`rom.ModalInterface`, refuses a time step above the explicit stability limit, runs the
loop and returns a :class:`Run`. The step is h < 2 / omega_max of what is integrated: the
retained modes' highest frequency, raised for the penalty law by its contact stiffness
(:func:`stability_limit`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from contact import kernel
from rom.interface import ModalInterface

__all__ = ["METHODS", "Run", "StepTooLarge", "contact_bounds", "lagrange_flexibility", "simulate",
           "stability_limit"]

METHODS = {"lagrange": 0, "lcp": 1, "penalty": 2}
_STATUS = {kernel.STATUS_COMPLETED: "completed", kernel.STATUS_DIVERGED: "diverged",
           kernel.STATUS_NONFINITE: "nonfinite"}


class StepTooLarge(ValueError):
    """The time step exceeds the explicit stability limit."""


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


def _casing_arrays(face: ModalInterface):
    c = face.casing
    return (np.ascontiguousarray(c.radial), np.ascontiguousarray(c.radial_slope),
            np.ascontiguousarray(c.tangential), np.ascontiguousarray(c.tangential_slope))


def _hermite_weights(s: np.ndarray) -> np.ndarray:
    """(..., 4) the kernel's surface rule at the local coordinates s."""
    return np.stack(kernel.hermite_weights(np.asarray(s, dtype=float)), axis=-1)


def contact_bounds(face: ModalInterface, samples: int = 256) -> np.ndarray:
    """(2,) m: largest radial interface displacement per unit norm of the casing's and of
    the disk's modal coordinates (casing: over the Hermite interpolant, sampled on
    ``samples`` points per element, with a 1% margin)."""
    vc, dvc, _, _ = _casing_arrays(face)
    w = _hermite_weights(np.linspace(0.0, 1.0, samples))
    nxt = np.roll(np.arange(vc.shape[0]), -1)
    vals = (w[:, None, 0, None] * vc[None] + w[:, None, 1, None] * dvc[None]
            + w[:, None, 2, None] * vc[nxt][None] + w[:, None, 3, None] * dvc[nxt][None])
    casing = float(np.sqrt((vals**2).sum(axis=-1)).max()) * 1.01
    disk = float(np.sqrt((face.disk.radial**2).sum(axis=1)).max()) * 1.01
    return np.array([casing, disk])


def _gap_gradients(face: ModalInterface, offset: float) -> np.ndarray:
    """(N, m) gap gradients G_N,j with the blades at theta_j + offset, at rest."""
    c, d = face.casing, face.disk
    n = c.n_points
    x = ((d.angles + offset - c.angles[0]) / (2 * np.pi)) % 1.0 * n
    e = np.minimum(np.floor(x).astype(int), n - 1)
    s = x - e
    e1 = (e + 1) % n
    w = _hermite_weights(s)
    cas = (w[:, 0, None] * c.radial[e] + w[:, 1, None] * c.radial_slope[e]
           + w[:, 2, None] * c.radial[e1] + w[:, 3, None] * c.radial_slope[e1])
    return np.hstack([cas, -d.radial])


def stability_limit(face: ModalInterface, *, method: str, penalty_stiffness: float) -> float:
    """The largest stable step 2 / omega_max (s) of what is integrated.

    For the penalty law omega_max^2 is the largest eigenvalue of diag(omega^2) + k_p G^T G
    with every blade in contact (G the (N, m) gap gradients), over 16 positions of the
    blades within one blade spacing: an upper estimate of the law's stiffening.
    """
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    top = float(omega.max()) ** 2
    if method == "penalty":
        spacing = 2 * np.pi / face.n_blades
        for offset in np.linspace(0.0, spacing, 16, endpoint=False):
            g = _gap_gradients(face, offset)
            stiff = np.diag(omega**2) + penalty_stiffness * g.T @ g
            top = max(top, float(np.linalg.eigvalsh(stiff).max()))
    return 2.0 / math.sqrt(top) if top > 0 else math.inf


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
    c = sp.csr_matrix(matrix)
    return (c.indptr.astype(np.int64), c.indices.astype(np.int64),
            np.ascontiguousarray(c.data, dtype=float))


def gap_fields(values: list[np.ndarray]):
    """(synthesis, spectral, CSR...) of fields sampled at n equally spaced points, for the
    kernel's gap pass (contact.kernel._field).

    The fields of a cyclic structure's modes are pure harmonics of the points: in the real
    Fourier basis F each mode is two coefficients, so C = F^T values is sparse (entries
    below 1e-14 of the largest are the transform's round-off) and values = F C costs
    nnz(C) + n^2 instead of n m per evaluation. Used where that is cheaper; otherwise the
    values themselves (a dense CSR) with no synthesis.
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
    mats = coefs if spectral else values
    return (synth if spectral else np.zeros((1, 1)), spectral) + tuple(_csr(m) for m in mats)


def _modal_factor(s, h: float) -> np.ndarray:
    """(m,) a = 1 / (1/h^2 + xi omega / h): the scheme's response of each mode to a force."""
    return 1.0 / (1.0 / h**2 + s.damping * s.omega / h)


def lagrange_flexibility(face: ModalInterface, step: float):
    """(F_c, F_b, corr, exact) of the "lagrange" treatment at step h (contact.kernel).

    With the physical interface block of M^-1 in the file (the pair basis of a model with a
    mass matrix): F = h^2 S M^-1 S^T and corr = h^2, the paper's physical correction projected
    on the modes. Otherwise the basis's own: F = S diag(a) S^T and corr = a, the exact
    multipliers of the integrated model (the explicit scheme's response is diag(a) per mode,
    so the corrected gaps close exactly; docs/model.md 4.2 with [M/h^2 + D/2h]^-1). ``exact``
    says which: True for the basis's own.
    """
    c, d = face.casing, face.disk
    if c.flexibility is not None and d.flexibility is not None:
        h2 = step * step
        return h2 * c.flexibility, h2 * d.flexibility, np.full(face.n_modes, h2), False
    ac, ad = _modal_factor(c, step), _modal_factor(d, step)
    sc, sd = c.sampling(), d.sampling()
    return (sc * ac) @ sc.T, (sd * ad) @ sd.T, np.concatenate([ac, ad]), True


def simulate(face: ModalInterface, *, speed: float, clearance: float, friction: float,
             method: str, step: float, duration: float, output_rate: float,
             pulse_amplitude: float, pulse_duration: float, divergence_amplitude: float,
             penalty_stiffness: float = 1e8, initial_displacement: np.ndarray | None = None,
             initial_velocity: np.ndarray | None = None, lcp_iterations: int = 200,
             lcp_tolerance: float | None = None, energy: bool = False,
             mode_energy: bool = False, allow_unstable: bool = False) -> Run:
    """Integrate the contact dynamics at one rotation speed.

    Parameters
    ----------
    face : the modal interface (m modes in all, casing first).
    speed : rad/s rotation speed Omega (counter-clockwise > 0).
    clearance : m, gap at rest g0; friction : Coulomb coefficient mu.
    method : "lagrange", "lcp" or "penalty" (module :mod:`contact.kernel`).
    step : s, time step h (refused above :func:`stability_limit`).
    duration : s; output_rate : Hz (outputs every round(1 / (rate h)) steps, at least 1).
    pulse_amplitude : N, constant modal force on q_c1 during ``pulse_duration`` s (along
        the interface's generalised force direction ``face.pulse``), applied over the
        nearest whole number of steps; a pulse shorter than half a step is applied at the
        first step with the same impulse.
    divergence_amplitude : m, radial amplitude that stops the run.
    initial_displacement, initial_velocity : (m,) state at t = 0 (default rest).
    lcp_iterations, lcp_tolerance : Gauss-Seidel sweeps and tolerance (m, default
        1e-9 clearance) of the "lcp" method.
    energy, mode_energy : keep the energy audit (``Run.energy``) and each mode's energy
        (``Run.mode_energy``) at the outputs (contact.kernel.integrate).
    allow_unstable : run a step at or above the stability limit instead of refusing it (for
        studies of where the scheme fails, bench/atlas.py; such a run blows up).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {tuple(METHODS)}, got {method!r}")
    for name, value in (("step", step), ("duration", duration), ("output_rate", output_rate),
                        ("clearance", clearance), ("divergence_amplitude",
                                                   divergence_amplitude)):
        if not (value > 0 and math.isfinite(value)):
            raise ValueError(f"{name} must be positive and finite, got {value}")
    if not (speed >= 0 and math.isfinite(speed)):
        # the friction directions assume the counter-clockwise rotation of docs/model.md
        raise ValueError(f"speed must be >= 0 and finite (counter-clockwise rotation), got "
                         f"{speed}")
    c, d = face.casing, face.disk
    mc, mb = c.n_modes, d.n_modes
    m = mc + mb
    limit = stability_limit(face, method=method, penalty_stiffness=penalty_stiffness)
    if step >= limit and not allow_unstable:
        raise StepTooLarge(f"time step {step:.4g} s is above the explicit stability limit "
                           f"2/omega_max = {limit:.4g} s of the {method} model "
                           f"(omega_max = {2 / limit:.4g} rad/s)")
    vc, dvc, uc, duc = _casing_arrays(face)
    omega = np.concatenate([c.omega, d.omega])
    xi = np.concatenate([c.damping, d.damping])
    n_steps = int(math.ceil(duration / step - 1e-9))
    out_every = max(1, int(round(1.0 / (output_rate * step))))
    n_out = n_steps // out_every + 2
    # the pulse lasts the nearest whole number of steps; one shorter than half a step would
    # be lost: it is then applied at step 0 alone with its impulse F tau kept (the scheme
    # with its second-order start gives a force of step 0 half a step's weight: 2 F tau / h)
    pulse_steps = int(round(pulse_duration / step))
    scale = 1.0
    if pulse_steps == 0:
        pulse_steps, scale = 1, 2.0 * pulse_duration / step
    pulse = np.asarray(face.pulse, dtype=float) * pulse_amplitude * scale
    q0 = np.zeros(m) if initial_displacement is None else np.array(initial_displacement, float)
    v0 = np.zeros(m) if initial_velocity is None else np.array(initial_velocity, float)
    # q_{-1} from Taylor: q0 - h v0 + h^2/2 a0 (second-order start)
    f0 = pulse if pulse_steps > 0 else np.zeros(m)
    a0 = f0 - 2 * xi * omega * v0 - omega**2 * q0
    qm1 = q0 - step * v0 + 0.5 * step**2 * a0
    fc, fb, corr, exact_w = lagrange_flexibility(face, step) if method == "lagrange" else \
        (np.zeros((1, 1)), np.zeros((1, 1)), np.zeros(m), False)
    tol = 1e-9 * clearance if lcp_tolerance is None else lcp_tolerance
    nb = d.n_points
    t_out = np.zeros(n_out)
    q_out = np.zeros((n_out, 4))
    amp_out = np.zeros((n_out, 2))
    gap_out = np.zeros((n_out, nb))
    f_out = np.zeros((n_out, nb))
    energy_out = np.zeros((n_out if energy or mode_energy else 0, len(kernel.ENERGY_NAMES)))
    mode_energy_out = np.zeros((n_out if mode_energy else 0, m))
    stats = kernel.integrate(
        omega, xi, mc, float(c.angles[0]), vc, dvc, uc, duc,
        np.ascontiguousarray(d.angles, dtype=float), np.ascontiguousarray(d.radial),
        np.ascontiguousarray(d.tangential), gap_fields([d.radial, d.tangential]),
        gap_fields([vc, dvc]), float(d.radius), float(clearance), float(friction),
        float(speed), float(step), n_steps, out_every, q0, qm1, pulse, pulse_steps,
        METHODS[method], float(penalty_stiffness), np.ascontiguousarray(fc),
        np.ascontiguousarray(fb), corr, exact_w, contact_bounds(face),
        float(divergence_amplitude), np.ascontiguousarray(face.to_pair, dtype=float),
        int(lcp_iterations), float(tol), t_out, q_out, amp_out, gap_out, f_out, energy_out,
        mode_energy_out)
    info = {name: float(v) for name, v in stats._asdict().items()}
    k = int(info["outputs"])
    info.update(step=float(step), stability_limit=float(limit), steps_requested=n_steps,
                output_every=out_every)
    return Run(time=t_out[:k], q=q_out[:k], amplitude=amp_out[:k], gap=gap_out[:k],
               normal_force=f_out[:k], status=_STATUS[int(info["status"])], stats=info,
               energy=energy_out[:k] if energy or mode_energy else None,
               mode_energy=mode_energy_out[:k] if mode_energy else None)
