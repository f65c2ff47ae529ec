"""Speed sweeps: one run per rotation speed, each written to its own file.

:func:`run_speed` plans (contact.plan.plan_run), integrates and classifies one speed, going
on until its class settles (:func:`settle`);
:func:`speed_task` is that run on an engine's worker, returning its :class:`~contact.results.Row`
and its file's bytes; :func:`run_sweep` sends every speed of a list through an engine
(contact.engine: this process, local worker processes or Dask), writes ``speed-XXX.npz`` per
speed (:mod:`contact.encoding`) and ``sweep.npz`` (:mod:`contact.results`) and returns the
:class:`~contact.results.SweepResult`.
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from contact.classify import classify, tail_start
from contact.encoding import SimulationResult, write_simulation
from contact.energy import (
    by_diameter,
    energy_pattern,
    group_frequencies,
    mode_groups,
    tail_energy,
)
from contact.integrator import Integration
from contact.plan import (
    ENSEMBLE_MEMBERS,
    RunPlan,
    RunSettings,
    base_steps,
    plan_run,
    pulse_amplitude,
)
from contact.results import RESUME_FILE, Row, SweepResult, simulation_filename, write_sweep
from rom.files import atomic_path, content_digest, file_digest
from rom.interface import ModalInterface

__all__ = ["ENSEMBLE_MEMBERS", "KickEnsemble", "KickSearch", "interacts_at", "kick_threshold",
           "nominal_reach", "run_speed", "run_sweep", "settle", "solver_failure_reason",
           "speed_task"]


def _judged(face: ModalInterface, run, speed: float):
    """The class of a run so far (contact.classify), its envelope window a period of the
    slowest pair or a revolution, whichever is longer."""
    window = max(2 * math.pi / float(face.pair_omega.min()), 2 * math.pi / speed)
    return classify(time=run.time, q=run.q, amplitude=run.amplitude.max(axis=1),
                    normal_force=run.normal_force, status=run.status,
                    n_blades=face.n_blades, k=face.k, window=window)


def _tail_stress(run) -> dict:
    """The largest von Mises stress (Pa) and rotation (rad) of each structure over the run's
    tail (the part its class is judged on, contact.classify.TAIL): the rubbing motion's own,
    where the peak over the run is mostly the starting pulse's (none for a structure without
    rows)."""
    if not run.time.size:
        return {}
    in_tail = run.time >= tail_start(run.time)
    out = {}
    for what in ("stress", "rotation"):
        values = getattr(run, what)
        if values is None:
            continue
        # (NaN at the outputs the rows skip, contact.integrator.STRESS_RATE, and for a
        # structure without rows)
        out.update({f"tail_{what}_{part}": float(np.nanmax(values[in_tail, i]))
                    for i, part in enumerate(("casing", "disk"))
                    if np.isfinite(values[in_tail, i]).any()})
    return out


def settle(face: ModalInterface, plan: RunPlan, base: int):
    """Integrate ``plan`` until its class settles: (the run, its class, the classes judged).

    The run is judged at half its requested length ``base`` (steps) and at ``base``; while
    the two last judgements differ, or the last one's tail growth or contact is near a rule's
    threshold (``Classification.near_threshold``), it goes on by ``base / 2`` steps, up to
    the plan's n_steps (``max_extension`` times ``base``, contact.plan.plan_run). A run that
    stops (diverged, non-finite) is judged there. ``judged`` lists (steps, motion) at each
    judgement.
    """
    work = Integration(face, plan)
    half = max(1, base // 2)
    work.advance(half)
    run = work.run()
    cls = _judged(face, run, plan.speed)
    judged = [(work.step, cls.motion)]
    target = base
    while not work.finished:
        work.advance(target)
        run = work.run()
        previous, cls = cls, _judged(face, run, plan.speed)
        judged.append((work.step, cls.motion))
        if cls.motion == previous.motion and not cls.near_threshold:
            break
        target = work.step + half
    if not work.finished:  # settled: end here, with the last step's output, judged again
        work.close()
        run = work.run()
        cls = _judged(face, run, plan.speed)
        judged[-1] = (work.step, cls.motion)
    return run, cls, judged


def run_speed(face: ModalInterface, settings: RunSettings, speed: float, *,
              step: float | None = None, allow_unstable: bool = False,
              kick: KickSearch | KickEnsemble | None = None) -> SimulationResult:
    """Integrate and classify one speed (:func:`settle`); ``step`` overrides the derived
    step, and ``allow_unstable`` runs one at or above the stability limit
    (contact.plan.make_plan, for studies of where the scheme fails); with ``kick``, the
    speed's kick threshold too (:func:`kick_threshold`: stats kick_low, kick_high, NaN where
    not found, and kick_runs); with a :class:`KickEnsemble`, the share of its kicks that
    interact (stats rub_share, rub_members; the speed's own run is the ensemble's middle)."""
    plan = plan_run(face, settings, speed, step=step, allow_unstable=allow_unstable)
    run, cls, judged = settle(face, plan, base_steps(plan, settings))
    stats = dict(run.stats)
    confidence, reason = cls.confidence, cls.reason
    failures = int(stats["solver_failures"])
    if failures:  # the iterate applied in those steps is not a solution: say so
        reason = "; ".join(filter(None, [solver_failure_reason(
            failures, int(stats["contact_steps"]), stats["first_solver_failure"],
            settings.method), reason]))
        confidence = "low"
    steps = int(stats["steps"])

    def revolutions(n: int) -> float:
        return n * plan.step * speed / (2 * math.pi)

    if steps >= plan.n_steps > judged[0][0] and len(judged) > 2 and (
            judged[-1][1] != judged[-2][1] or cls.near_threshold):
        reason = "; ".join(filter(None, [reason, (
            f"the class had not settled at the cap of {revolutions(steps):.4g} revolutions "
            f"(time.max_extension): " + ", ".join(
                f"{m} at {revolutions(n):.4g}" for n, m in judged))]))
        confidence = "low"
    duration = steps * plan.step
    stats.update(contact_fraction=float(stats["contact_steps"] / max(stats["steps"], 1.0)),
                 growth_rate=cls.growth_rate, tail_contact=cls.tail_contact,
                 tail_amplitude=cls.tail_amplitude, confidence=confidence,
                 confidence_reason=reason,
                 static_disk=float(cls.static_disk), duration=float(duration),
                 revolutions=float(revolutions(steps)),
                 judgements=float(len(judged)),
                 pulse_amplitude=float(plan.pulse_amplitude), modes=face.n_modes,
                 blade_duty_min=cls.blade_duty_min_max[0],
                 blade_duty_max=cls.blade_duty_min_max[1])
    stats.update(_tail_stress(run))
    groups = mode_groups(face)
    tail = tail_energy(run.block_time, run.block_energy, run.time, groups,
                       run.block_samples)
    stats.update(tail_energy_nd=tail.by_nd.tolist(), energy_pattern=energy_pattern(tail),
                 family_pattern=energy_pattern(tail, families=True))
    if isinstance(kick, KickEnsemble):
        reach = nominal_reach(face, settings)
        hits = [cls.motion != "damped"] + [
            interacts_at(face, settings, speed, reach * f, step=step,
                         allow_unstable=allow_unstable) for f in kick.factors() if f != 1.0]
        stats.update(rub_share=float(sum(hits) / len(hits)), rub_members=float(len(hits)))
    elif kick is not None:
        low, high, runs = kick_threshold(face, settings, speed, kick, step=step,
                                         allow_unstable=allow_unstable,
                                         known=(nominal_reach(face, settings), cls.motion))
        stats.update(kick_low=math.nan if low is None else float(low),
                     kick_high=math.nan if high is None else float(high),
                     kick_runs=float(runs))
    return SimulationResult(omega=float(speed), time=run.time, q=run.q, gap=run.gap,
                            normal_force=run.normal_force,
                            blade_angles=np.asarray(face.disk.angles, dtype=float),
                            friction=settings.friction, step=float(plan.step),
                            method=settings.method, model=settings.model, motion=cls.motion,
                            status=run.status, stats=stats, block_time=run.block_time,
                            block_energy=by_diameter(run.block_energy, groups),
                            casing_point=run.casing_point,
                            casing_point_angle=float(face.casing.angles[0]))


def interacts_at(face: ModalInterface, settings: RunSettings, speed: float, reach: float, *,
                 step: float | None = None, allow_unstable: bool = False) -> bool:
    """Whether ``speed`` interacts (its :func:`settle`d class is not damped) when kicked by a
    pulse of ``reach`` clearances (contact.plan's pulse_reach)."""
    s = replace(settings, pulse_amplitude=0.0, pulse_reach=float(reach))
    plan = plan_run(face, s, speed, step=step, allow_unstable=allow_unstable)
    return settle(face, plan, base_steps(plan, s))[1].motion != "damped"


@dataclass(frozen=True)
class KickEnsemble:
    """The kicks of study.kick = "ensemble": ``members`` (odd, :data:`ENSEMBLE_MEMBERS` by
    default) evenly spaced over the speed's own scaled by 1 -+ ``spread``, the speed's own in
    the middle."""

    spread: float
    members: int = ENSEMBLE_MEMBERS

    def __post_init__(self):
        if not 0 < self.spread < 1:
            raise ValueError("KickEnsemble: expected 0 < spread < 1")
        if self.members < 3 or self.members % 2 == 0:
            raise ValueError("KickEnsemble: expected an odd number of members, at least 3")

    def factors(self) -> tuple[float, ...]:
        """The kicks over the speed's own, ascending (1.0 the middle; for five, 1 -+ spread
        and 1 -+ spread / 2)."""
        s, half = self.spread, (self.members - 1) // 2
        return tuple(1.0 + s * ((i - half) / half) for i in range(self.members))


@dataclass(frozen=True)
class KickSearch:
    """The bisection of :func:`kick_threshold`, in clearances of reach (contact.plan's
    pulse_reach): the bracket [low, high] searched, down to ``tolerance`` wide."""

    low: float
    high: float
    tolerance: float

    def __post_init__(self):
        if not 0 < self.low < self.high or not self.tolerance > 0:
            raise ValueError("KickSearch: expected 0 < low < high and tolerance > 0")


def kick_threshold(face: ModalInterface, settings: RunSettings, speed: float,
                   search: KickSearch, *, known: tuple[float, str] | None = None,
                   step: float | None = None,
                   allow_unstable: bool = False) -> tuple[float | None, float | None, int]:
    """The smallest starting kick that makes ``speed`` interact, bracketed by bisection.

    A kick is the pulse's reach in clearances (the free casing's response to it over the
    clearance, contact.plan.pulse_amplitude); a run interacts when its class
    (:func:`settle`) is not damped. Runs at ``search.high``, then ``search.low``, then
    bisects the bracket until it is at most ``search.tolerance`` wide; ``known`` (reach,
    motion) is a run already made (the sweep's own) and is used where it falls in the
    bracket. Returns (the largest kick found damped, the smallest found interacting, runs
    made): (high, None) when even ``search.high`` is damped, (None, low) when ``search.low``
    already interacts. The bisection assumes one threshold in the bracket; where the rub
    starts and stops again with the kick it finds one of them.
    """
    runs = 0

    def interacts(reach: float) -> bool:
        nonlocal runs
        runs += 1
        return interacts_at(face, settings, speed, reach, step=step,
                            allow_unstable=allow_unstable)

    if not interacts(search.high):
        return search.high, None, runs
    if interacts(search.low):
        return None, search.low, runs
    low, high = search.low, search.high
    if known is not None and low < known[0] < high:
        if known[1] == "damped":
            low = known[0]
        else:
            high = known[0]
    while high - low > search.tolerance:
        mid = 0.5 * (low + high)
        if interacts(mid):
            high = mid
        else:
            low = mid
    return low, high, runs


def nominal_reach(face: ModalInterface, settings: RunSettings) -> float:
    """The sweep's own kick in clearances (a given pulse_amplitude converted)."""
    if settings.pulse_amplitude <= 0:
        return settings.pulse_reach
    unit = pulse_amplitude(face, replace(settings, pulse_amplitude=0.0, pulse_reach=1.0))
    return settings.pulse_amplitude / unit


def solver_failure_reason(failures: int, contact_steps: int, first: float,
                          method: str) -> str:
    """The record of a run whose contact solver failed (contact.laws: the iteration cap of
    ``lcp`` or of the active set of ``lagrange`` hit, or a singular system)."""
    return (f"the {method} contact solver failed in {failures} of {contact_steps} contact "
            f"steps (first at t = {first:.4g} s): an iteration cap was hit or the system was "
            "singular, and what it applied there is not a solution")


def speed_task(face, settings, speed, extra=None) -> tuple[Row, bytes]:
    """One speed on an engine's worker: its row and its file's bytes (the worker need not see
    the caller's directory); ``extra`` goes to :func:`run_speed`."""
    result = run_speed(face, settings, speed, **(extra or {}))
    with tempfile.TemporaryDirectory(prefix="modalrub-speed-") as tmp:
        path = Path(tmp) / "speed.npz"
        write_simulation(path, result)
        return Row.of(result), path.read_bytes()


def _resume_keys(resume: str, face: ModalInterface, settings: RunSettings, speeds,
                 extra: dict) -> list[str]:
    """Each speed's content address: the caller's key (what made the interface, the code), the
    model integrated (its basis and every mode's frequency: the cheap basis and the full order
    of rom.basis = "auto" run from the same files), the run settings, the speed exactly and
    the extras (kick)."""
    model = [face.basis, face.n_modes, content_digest(
        np.ascontiguousarray(face.disk.omega).tobytes(),
        np.ascontiguousarray(face.casing.omega).tobytes())]
    base = json.dumps([resume, model, asdict(settings), repr(sorted(extra.items()))],
                      sort_keys=True, default=repr)
    return [content_digest(base.encode(), float(w).hex().encode()) for w in speeds]


def _finished(directory: Path, files, keys) -> tuple[dict[int, Row], dict]:
    """The speeds a previous, interrupted run of the same sweep finished (their record's key
    is this run's and their file is the one recorded, by digest), and their record."""
    try:
        record = json.loads((directory / RESUME_FILE).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return {}, {}
    done, kept = {}, {}
    for i, (name, key) in enumerate(zip(files, keys, strict=True)):
        entry = record.get(name) if isinstance(record, dict) else None
        if not isinstance(entry, dict) or entry.get("key") != key:
            continue
        try:
            if file_digest(directory / name) != entry.get("digest"):
                continue
            done[i] = Row.from_dict(entry.get("row"), str(directory / RESUME_FILE))
        except (OSError, ValueError):
            continue
        kept[name] = entry
    return done, kept


class _Lines:
    """One line on stderr per finished speed, with the time so far and an estimate of the
    time left (the mean of this run's speeds so far; the speeds kept from an interrupted run
    cost nothing): the progress of a sweep where stderr is not a terminal."""

    def __init__(self, total: int, kept: int):
        self.total, self.done, self.kept = total, kept, kept
        self.start = time.perf_counter()

    def finished(self, omega: float, motion: str) -> None:
        self.done += 1
        elapsed = time.perf_counter() - self.start
        left = self.total - self.done
        estimate = f", about {_duration(elapsed / (self.done - self.kept) * left)} left" \
            if left else ""
        print(f"  simulate: {self.done}/{self.total} speeds, {omega:g} rad/s {motion} "
              f"({_duration(elapsed)}{estimate})", file=sys.stderr, flush=True)


def _duration(seconds: float) -> str:
    """"42 s", "3 min 20 s", "1 h 05 min"."""
    s = round(seconds)
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


def run_sweep(face: ModalInterface, settings: RunSettings, speeds, *, directory: str | Path,
              jobs: int = 1, progress: bool | str = False, engine=None,
              resume: str | None = None, **extra) -> SweepResult:
    """Run every speed, write the files into ``directory``, return the sweep.

    ``progress``: True, a progress bar; "lines", a line on stderr per finished speed with an
    estimate of the time left (where stderr is not a terminal); False, nothing.

    The runs go to ``engine`` (``contact.engine``; the results come back and are written
    here), by default a :class:`~contact.engine.LocalEngine` of ``jobs`` processes.
    ``extra`` goes to :func:`run_speed` (step, kick). With a ``resume`` key (a digest of what
    made ``face`` and of the code, the caller's), each finished speed is recorded in
    ``directory``/:data:`RESUME_FILE` (its key, its file's digest, its row), and a speed that
    an interrupted run of the same sweep finished is not run again (``info["resumed"]``).
    """
    from contact.engine import Interrupted, LocalEngine

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    speeds = [float(s) for s in speeds]
    files = [simulation_filename(i) for i in range(len(speeds))]
    keys = _resume_keys(resume, face, settings, speeds, extra) if resume is not None else None
    done, record = _finished(directory, files, keys) if keys is not None else ({}, {})
    bar = None
    if progress is True:
        from tqdm import tqdm
        bar = tqdm(total=len(speeds), desc="simulate", unit="speed")
    lines = _Lines(len(speeds), len(done)) if progress == "lines" else None
    own = engine is None
    if own:
        engine = LocalEngine(min(jobs, len(speeds)))
    rows: list[Row | None] = [done.get(i) for i in range(len(speeds))]
    if bar is not None and done:
        bar.update(len(done))
    interrupted = False
    try:
        shared = engine.share(face)
        # no more in flight than there are workers: a task waits here, not in a pipe to the
        # workers, so that stopping them (Ctrl-C) leaves nothing half-sent behind
        todo = [(i, w) for i, w in enumerate(speeds) if i not in done][::-1]
        # (local workers only: a Dask cluster takes every task at once, and grows)
        limit = engine.workers if isinstance(engine, LocalEngine) else len(todo)
        pending = {}
        while todo or pending:
            while todo and len(pending) < limit:
                i, w = todo.pop()
                pending[engine.submit(speed_task, shared, settings, w, extra)] = i
            for fut in engine.wait_any(pending):
                i = pending.pop(fut)
                row, data = fut.result()
                with atomic_path(directory / files[i]) as tmp:
                    Path(tmp).write_bytes(data)
                if keys is not None:  # recorded once its file is there
                    record[files[i]] = {"key": keys[i], "digest": content_digest(data),
                                        "row": row.as_dict()}
                    with atomic_path(directory / RESUME_FILE) as tmp:
                        Path(tmp).write_text(json.dumps(record))
                rows[i] = row  # finished: written (and recorded), counted by Interrupted
                if bar is not None:
                    bar.update()
                if lines is not None:
                    lines.finished(speeds[i], row.motion)
    except KeyboardInterrupt:  # Ctrl-C: the workers stopped, no sweep.npz written
        interrupted = True
        raise Interrupted(sum(r is not None for r in rows), len(speeds)) from None
    finally:
        if bar is not None:
            bar.close()
        if own:
            engine.close(abort=interrupted)
    info = asdict(settings)
    info.update(steps=[r.step for r in rows], k=face.k, n_blades=face.n_blades,
                basis=face.basis, modes=face.n_modes, resumed=len(done),
                group_frequencies=group_frequencies(face))
    sweep = SweepResult.from_rows(directory, rows, files, info)
    write_sweep(directory / "sweep.npz", sweep)
    return sweep
