"""Speed sweeps: one run per rotation speed, in parallel, each written to its own file.

:func:`run_speed` integrates and classifies one speed; :func:`run_sweep` runs a list of
speeds with ``jobs`` worker processes (``concurrent.futures``), writes
``speed-XXX.npz`` per speed and ``sweep.npz`` (:mod:`contact.results`) and returns the
:class:`~contact.results.SweepResult`.

Derived numbers (reason beside them):

- the time step, when ``step`` = 0: h = min(safety * 2 / omega_max, T_pass / steps_per_passage),
  the stability limit of what is integrated and an accuracy bound: T_pass = 2 pi / (N Omega),
  the blade passing period, over which a blade crosses about one casing element;
- the duration: ``duration`` s, or ``revolutions`` * 2 pi / Omega;
- the pulse amplitude, when ``pulse_amplitude`` = 0: the constant modal force F on q_c1 whose
  free (undamped) response after the pulse of length tau reaches ``pulse_reach`` times the
  clearance at the casing's peak: alpha_c 2 (F / omega_c^2) |sin(omega_c tau / 2)| =
  reach g0, alpha_c the casing's radial pattern peak per unit coordinate.
"""

from __future__ import annotations

import math
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from contact.classify import classify
from contact.integrator import simulate, stability_limit
from contact.results import (
    SimulationResult,
    SweepResult,
    simulation_filename,
    write_simulation,
    write_sweep,
)
from rom.files import atomic_path
from rom.interface import ModalInterface

__all__ = ["RunSettings", "critical_speed", "derive_pulse", "derive_step", "run_speed",
           "ROW_FIELDS", "run_sweep", "solver_failure_reason", "speed_task"]


@dataclass(frozen=True)
class RunSettings:
    """Everything of a run but the speed (SI units; the case keys of the same names)."""

    clearance: float
    friction: float
    method: str = "lcp"
    penalty_stiffness: float = 1e8
    lcp_iterations: int = 200
    step: float = 0.0
    safety: float = 0.5
    steps_per_passage: int = 100
    revolutions: float = 200.0
    duration: float = 0.0
    output_rate: float = 20000.0
    pulse_amplitude: float = 0.0
    pulse_reach: float = 2.0
    pulse_duration: float = 1e-4
    divergence_amplitude: float = 0.05
    model: str = "beam"

    def __post_init__(self):
        if self.method not in ("lagrange", "lcp", "penalty"):
            raise ValueError(f"RunSettings: unknown method {self.method!r}")
        if self.lcp_iterations < 1:
            raise ValueError("RunSettings: lcp_iterations must be >= 1")
        if self.step < 0 or self.duration < 0 or self.pulse_amplitude < 0:
            raise ValueError("RunSettings: step, duration and pulse_amplitude must be >= 0")


def derive_step(face: ModalInterface, settings: RunSettings, speed: float) -> float:
    """The time step at ``speed`` (module docstring); ``step`` > 0 is returned as given."""
    if settings.step > 0:
        return settings.step
    limit = stability_limit(face, method=settings.method,
                            penalty_stiffness=settings.penalty_stiffness)
    passage = 2 * math.pi / (face.n_blades * speed) / settings.steps_per_passage
    return min(settings.safety * limit, passage)


def derive_pulse(face: ModalInterface, settings: RunSettings) -> float:
    """The pulse amplitude (N) on q_c1 (module docstring); a given one is returned as is."""
    if settings.pulse_amplitude > 0:
        return settings.pulse_amplitude
    omega = float(face.pair_omega[0])
    alpha = float(face.pair_alpha[0])
    tau = settings.pulse_duration
    gain = 2 * abs(math.sin(omega * tau / 2)) / omega**2
    return settings.pulse_reach * settings.clearance / (alpha * gain)


def run_speed(face: ModalInterface, settings: RunSettings, speed: float, *,
              step: float | None = None, allow_unstable: bool = False) -> SimulationResult:
    """Integrate and classify one speed; ``step`` overrides the derived step, and
    ``allow_unstable`` runs one at or above the stability limit (contact.integrator.simulate,
    for studies of where the scheme fails)."""
    h = step if step is not None else derive_step(face, settings, speed)
    duration = settings.duration if settings.duration > 0 else \
        settings.revolutions * 2 * math.pi / speed
    pulse = derive_pulse(face, settings)
    run = simulate(face, speed=speed, clearance=settings.clearance,
                   friction=settings.friction, method=settings.method, step=h,
                   duration=duration, output_rate=settings.output_rate,
                   pulse_amplitude=pulse, pulse_duration=settings.pulse_duration,
                   divergence_amplitude=settings.divergence_amplitude,
                   penalty_stiffness=settings.penalty_stiffness,
                   lcp_iterations=settings.lcp_iterations, allow_unstable=allow_unstable)
    # the envelope window: a period of the slowest pair, or a revolution, whichever is longer
    window = max(2 * math.pi / float(face.pair_omega.min()), 2 * math.pi / speed)
    cls = classify(time=run.time, q=run.q, amplitude=run.amplitude.max(axis=1),
                   normal_force=run.normal_force, status=run.status,
                   n_blades=face.n_blades, k=face.k, window=window)
    stats = dict(run.stats)
    confidence, reason = cls.confidence, cls.reason
    failures = int(stats["solver_failures"])
    if failures:  # the iterate applied in those steps is not a solution: say so
        reason = "; ".join(filter(None, [solver_failure_reason(
            failures, int(stats["contact_steps"]), stats["first_solver_failure"],
            settings.method), reason]))
        confidence = "low"
    stats.update(contact_fraction=float(stats["contact_steps"] / max(stats["steps"], 1.0)),
                 growth_rate=cls.growth_rate, tail_contact=cls.tail_contact,
                 tail_amplitude=cls.tail_amplitude, confidence=confidence,
                 confidence_reason=reason,
                 static_disk=float(cls.static_disk), duration=float(duration),
                 pulse_amplitude=float(pulse), modes=face.n_modes,
                 blade_duty_min=cls.blade_duty_min_max[0],
                 blade_duty_max=cls.blade_duty_min_max[1])
    return SimulationResult(omega=float(speed), time=run.time, q=run.q, gap=run.gap,
                            normal_force=run.normal_force,
                            blade_angles=np.asarray(face.disk.angles, dtype=float),
                            friction=settings.friction, step=float(h), method=settings.method,
                            model=settings.model, motion=cls.motion, status=run.status,
                            stats=stats)


def solver_failure_reason(failures: int, contact_steps: int, first: float,
                          method: str) -> str:
    """The record of a run whose contact solver failed (contact.kernel: the iteration cap of
    ``lcp`` or of the active set of ``lagrange`` hit, or a singular system)."""
    return (f"the {method} contact solver failed in {failures} of {contact_steps} contact "
            f"steps (first at t = {first:.4g} s): an iteration cap was hit or the system was "
            "singular, and what it applied there is not a solution")


ROW_FIELDS = ("motion", "max_amplitude_casing", "max_amplitude_disk", "contact_fraction",
              "growth_rate", "step", "tail_amplitude", "confidence", "reason", "solver_failures")


def _row(result: SimulationResult) -> tuple:
    """A run's sweep row, the fields of :data:`ROW_FIELDS` in order."""
    s = result.stats
    return (result.motion, s["max_amplitude_casing"], s["max_amplitude_disk"],
            s["contact_fraction"], s["growth_rate"], result.step, s["tail_amplitude"],
            s["confidence"], s["confidence_reason"], int(s["solver_failures"]))


def _worker(args):
    face, settings, speed, path, extra = args
    result = run_speed(face, settings, speed, **extra)
    write_simulation(path, result)
    return _row(result)


def speed_task(face, settings, speed, extra=None) -> tuple[tuple, bytes]:
    """One speed on an engine's worker: its row (:data:`ROW_FIELDS`) and its file's bytes
    (the worker need not see the caller's directory); ``extra`` goes to :func:`run_speed`."""
    import tempfile

    result = run_speed(face, settings, speed, **(extra or {}))
    with tempfile.TemporaryDirectory(prefix="modalrub-speed-") as tmp:
        path = Path(tmp) / "speed.npz"
        write_simulation(path, result)
        return _row(result), path.read_bytes()


def critical_speed(omega, motion) -> float | None:
    """The lowest speed whose motion is not damped (None if all are damped)."""
    hits = [float(w) for w, m in zip(omega, motion, strict=True) if m != "damped"]
    return min(hits) if hits else None


def run_sweep(face: ModalInterface, settings: RunSettings, speeds, *, directory: str | Path,
              jobs: int = 1, progress: bool = False, engine=None, **extra) -> SweepResult:
    """Run every speed, write the files into ``directory``, return the sweep.

    The runs go to ``engine`` (``contact.engine``, e.g. a Dask cluster; the results come back
    and are written here) when given, else to ``jobs`` local worker processes.
    ``extra`` goes to :func:`run_speed` (step).
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    speeds = [float(s) for s in speeds]
    files = [simulation_filename(i) for i in range(len(speeds))]
    tasks = [(face, settings, w, directory / f, extra) for w, f in zip(speeds, files,
                                                                          strict=True)]
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(tasks), desc="simulate", unit="speed")
    rows = []
    if engine is not None:
        shared = engine.share(face)
        pending = {engine.submit(speed_task, shared, settings, w, extra): i
                   for i, w in enumerate(speeds)}
        rows = [None] * len(speeds)
        while pending:
            for fut in engine.wait_any(pending):
                i = pending.pop(fut)
                rows[i], data = fut.result()
                with atomic_path(directory / files[i]) as tmp:
                    Path(tmp).write_bytes(data)
                if bar is not None:
                    bar.update()
    elif jobs <= 1 or len(tasks) == 1:
        for task in tasks:
            rows.append(_worker(task))
            if bar is not None:
                bar.update()
    else:
        workers = min(jobs, len(tasks), os.cpu_count() or 1)
        # forkserver: forking a process that holds threads (numba, BLAS) can deadlock
        with ProcessPoolExecutor(max_workers=workers,
                                 mp_context=multiprocessing.get_context("forkserver")) as pool:
            futures = [pool.submit(_worker, task) for task in tasks]
            for fut in futures:
                rows.append(fut.result())
                if bar is not None:
                    bar.update()
    if bar is not None:
        bar.close()
    motion = tuple(r[0] for r in rows)
    col = lambda i: np.array([r[i] for r in rows], dtype=float)  # noqa: E731
    info = asdict(settings)
    info.update(steps=col(5).tolist(), k=face.k, n_blades=face.n_blades, basis=face.basis,
                modes=face.n_modes)
    sweep = SweepResult(directory=directory, omega=np.array(speeds), motion=motion,
                        max_amplitude_casing=col(1), max_amplitude_disk=col(2),
                        contact_fraction=col(3), growth_rate=col(4), files=tuple(files),
                        critical_speed_numerical=critical_speed(speeds, motion), info=info,
                        tail_amplitude=col(6), confidence=tuple(r[7] for r in rows),
                        reason=tuple(r[8] for r in rows),
                        solver_failures=np.array([r[9] for r in rows], dtype=np.int64))
    write_sweep(directory / "sweep.npz", sweep)
    return sweep
