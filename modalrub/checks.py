"""What a case may ask for: each value against its key, the keys against each other, and the
bounds of a run (its rim speed, steps, memory and files), each refusal a
``modalrub.errors.CaseError`` naming the key.
"""

from __future__ import annotations

import difflib
import math
from typing import Any

from contact.plan import passage_step, run_duration
from modalrub.errors import CaseError
from modalrub.schema import LINKED_KEYS, Case, expected, format_value

__all__ = ["ANNOUNCE_SECONDS", "MAX_CRITICAL_FRACTION", "MAX_OUTPUT_BYTES", "MAX_STEPS",
           "MAX_SWEEP_BYTES", "MAX_TIP_SPEED", "STEPS_PER_SECOND", "STEP_RATES",
           "WAVE_SPEED_RANGE", "check_consistency", "check_map_size", "check_rim_speed",
           "check_run_size", "check_value", "did_you_mean", "sweep_estimate"]

# Bounds of what a case may ask for (refused up front, with the estimate)
MAX_TIP_SPEED = 2000.0  # m/s rim speed; fan tips run at about 500 m/s
MAX_CRITICAL_FRACTION = 100.0  # study.speed_unit = "critical": speeds up to 100 Omega_ct
WAVE_SPEED_RANGE = (10.0, 1e5)  # m/s, sqrt(E / rho): rubber ~30, steel ~5200, diamond ~18000
MAX_OUTPUT_BYTES = 2 * 1024**3  # outputs one speed keeps in memory
MAX_SWEEP_BYTES = 16 * 1024**3  # result files of a whole sweep (of a whole map too)
MAX_REFINE_LEVELS = 20  # bisections of an adaptive map's widest coarse interval (1e6-fold)
MAX_STEPS = 1e10  # time steps of a whole sweep
# Steps/s of one worker in sustained contact and free: bench/integrator.py's medians on the
# beam model (docs/contact.md 6; the full order with the exact propagator, as rom.basis =
# "auto" runs it), the range of the estimate printed before a long sweep
STEP_RATES = {"pair": (3.0e6, 3.2e6), "craig-bampton": (5.2e5, 3.0e6),
              "full order": (2.8e5, 2.1e6)}
# the rate of the time a refused sweep would take: the default's verdicts in contact
STEPS_PER_SECOND = STEP_RATES["full order"][0]
ANNOUNCE_SECONDS = 30.0  # a sweep estimated to take longer is announced before it starts


def check_value(path, dotted: str, value: Any, typ, meta: dict):
    """One value of the key ``dotted`` (type ``typ``, schema entry ``meta``), checked and
    normalised (floats, tuples); CaseError naming the key and what was expected."""
    if typ is bool:
        ok = isinstance(value, bool)
    elif typ is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif typ is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if ok:
            value = float(value)
            ok = math.isfinite(value)
    elif typ is str:
        ok = isinstance(value, str)
    elif typ is list:
        ok = isinstance(value, list) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value)
        if ok:
            bad = [v for v in value if not (math.isfinite(v) and v > 0)]
            if bad:
                raise CaseError(path, dotted, f"expected {expected(meta, typ)}, got {value!r} "
                                f"({format_value(float(bad[0]))} is not a finite number > 0)")
            value = tuple(float(v) for v in value)
    else:  # pragma: no cover - schema error
        raise TypeError(typ)
    if ok and meta["choices"] is not None:
        ok = value in meta["choices"]
    if ok and typ in (int, float):
        lo, hi = meta["low"], meta["high"]
        if lo is not None and (value < lo or (meta["low_open"] and value == lo)):
            ok = False
        if hi is not None and value > hi:
            ok = False
    if not ok:
        raise CaseError(path, dotted, f"expected {expected(meta, typ)}, got {value!r}")
    return value


def did_you_mean(word: str, options) -> str:
    """`` (did you mean 'X'?)`` for the option closest to ``word``, or nothing."""
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def check_consistency(path, case: Case) -> None:
    """The keys of a case against each other and the bounds of its run (CaseError naming
    the key); the run size waits for the modes when the speeds are fractions of Omega_ct."""
    d, m = case.disk, case.model
    if d.blade_length >= d.tip_radius:
        raise CaseError(path, "disk.blade_length", f"expected less than disk.tip_radius "
                        f"({d.tip_radius}), got {d.blade_length}")
    if d.hub_radius >= d.tip_radius - d.blade_length:
        raise CaseError(path, "disk.hub_radius", "expected less than the blade root radius "
                        f"(tip_radius - blade_length = {d.tip_radius - d.blade_length:g}), "
                        f"got {d.hub_radius}")
    if not 2 * m.nodal_diameter < d.n_blades:
        raise CaseError(path, "model.nodal_diameter", "expected an integer in "
                        f"[2, {(d.n_blades - 1) // 2}] (below N/2 for N = {d.n_blades}), "
                        f"got {m.nodal_diameter}")
    _check_geometry(path, case)
    _check_materials(path, case)
    _check_calibration(path, case)
    st = case.study
    if st.kick != "single" and st.grid:
        raise CaseError(path, "study.kick", "expected 'single' with a study grid (a map's "
                        f"points are one kick each; the kick {st.kick} is the plain sweep's)")
    if st.kick == "threshold" and not st.kick_min < st.kick_max:
        raise CaseError(path, "study.kick_max", f"expected more than study.kick_min "
                        f"({st.kick_min:g}), got {st.kick_max:g}")
    if case.time.scheme == "exact" and case.contact.method == "penalty":
        raise CaseError(path, "time.scheme", "expected 'central' with contact.method = "
                        "'penalty' (the penalty law's contact stiffness is explicit: it has a "
                        "stability limit of its own)")
    if m.casing_max_k < m.nodal_diameter:
        raise CaseError(path, "model.casing_max_k", "expected at least model.nodal_diameter "
                        f"({m.nodal_diameter}), got {m.casing_max_k}")
    s = case.study
    if not s.speeds and s.speed_count > 1 and s.speed_stop <= s.speed_start:
        raise CaseError(path, "study.speed_stop", f"expected more than study.speed_start "
                        f"({s.speed_start}), got {s.speed_stop}")
    if s.grid and s.adaptive:
        coarse = sorted(set(case.speed_values()))
        widest = max((b - a for a, b in zip(coarse, coarse[1:], strict=False)), default=0.0)
        if not s.refine_tolerance < widest:
            raise CaseError(path, "study.refine_tolerance", "expected less than the widest "
                            f"interval of the coarse speeds ({widest:g} {s.speed_unit}) for "
                            f"an adaptive map to refine, got {s.refine_tolerance:g}")
        finest = widest / 2**MAX_REFINE_LEVELS
        if s.refine_tolerance < finest:
            raise CaseError(path, "study.refine_tolerance", f"expected at least {finest:.3g} "
                            f"{s.speed_unit} (the widest coarse interval, {widest:g}, bisected "
                            f"{MAX_REFINE_LEVELS} times), got {s.refine_tolerance:g}")
    if s.speed_unit == "critical":
        top = max(case.speed_values())
        if top > MAX_CRITICAL_FRACTION:
            raise CaseError(path, _top_speed_key(case),
                            f"expected fractions of the critical speed of at most "
                            f"{MAX_CRITICAL_FRACTION:g} (study.speed_unit = 'critical'), "
                            f"got {top:g}")
        return  # the speeds, hence the run size, are known once the modes are
    check_rim_speed(path, case, case.speeds())
    check_run_size(path, case)


def _top_speed_key(case: Case) -> str:
    """The key that sets the sweep's highest speed."""
    s = case.study
    if s.speeds:
        return "study.speeds"
    return "study.speed_stop" if s.speed_count > 1 else "study.speed_start"


def check_rim_speed(path, case: Case, speeds) -> None:
    """Refuse speeds (rad/s) whose rim speed Omega R_b exceeds MAX_TIP_SPEED (at load, or once
    the speeds are known when they are fractions of Omega_ct)."""
    top = max(speeds)
    rim = top * case.disk.tip_radius
    if rim > MAX_TIP_SPEED:
        unit = case.study.speed_unit
        given = "" if unit == "rad/s" else \
            f"{max(case.speed_values()):g} {'Omega_ct' if unit == 'critical' else unit} = "
        raise CaseError(path, _top_speed_key(case), "expected a rim speed Omega "
                        f"disk.tip_radius of at most {MAX_TIP_SPEED:g} m/s (no blade survives "
                        f"more), got {given}{top:g} rad/s ({rim:.3g} m/s)")


def _check_calibration(path, case: Case) -> None:
    """[calibration]: one target per nodal diameter, each an integer of its own, at least 2
    (whether it is below N/2 is checked by ``modalrub calibrate``, which uses them)."""
    cal = case.calibration
    ks = cal.nodal_diameters
    bad = [k for k in ks if not (float(k).is_integer() and k >= 2)]
    if not ks or bad:
        raise CaseError(path, "calibration.nodal_diameters", "expected a non-empty list of "
                        f"integers >= 2, got {format_value(ks)}")
    if len(set(ks)) != len(ks):
        raise CaseError(path, "calibration.nodal_diameters", "expected each nodal diameter "
                        f"once, got {format_value(ks)}")
    if len(cal.targets) != len(ks):
        raise CaseError(path, "calibration.targets", f"expected {len(ks)} critical speeds, "
                        "one per calibration.nodal_diameters, got "
                        f"{format_value(cal.targets)}")


def _check_geometry(path, case: Case) -> None:
    """The blade tips inside the casing's inner face, with a gap at rest they can hold."""
    d, c = case.disk, case.casing
    inner = c.radius - c.thickness / 2
    if c.thickness >= c.radius:
        raise CaseError(path, "casing.thickness", f"expected less than casing.radius "
                        f"({c.radius}), got {c.thickness}")
    if d.tip_radius >= inner:
        raise CaseError(path, "disk.tip_radius", "expected less than the casing's inner "
                        f"radius (casing.radius - casing.thickness / 2 = {inner:g} m), got "
                        f"{d.tip_radius}")
    root = d.tip_radius - d.blade_length
    linked = {name: getattr(d, name) for name in LINKED_KEYS}
    if any(linked.values()):
        for name, value in linked.items():
            if value <= 0:
                raise CaseError(path, f"disk.{name}", "expected a value > 0 (the linked disk "
                                f"needs all of {', '.join(LINKED_KEYS)}, the solid annulus "
                                f"none of them), got {value}")
        lo, hi = d.link_radius - d.link_thickness / 2, d.link_radius + d.link_thickness / 2
        top = root - d.platform_thickness
        if not d.hub_radius < lo < hi < top:
            raise CaseError(path, "disk.link_radius", "expected the links (link_radius +- "
                            f"link_thickness / 2 = {lo:g} .. {hi:g} m) between "
                            f"disk.hub_radius ({d.hub_radius:g} m) and the platforms' "
                            f"underside (root radius - platform_thickness = {top:g} m)")
    if case.contact.clearance >= c.radius - root:
        raise CaseError(path, "contact.clearance", "expected less than casing.radius - "
                        f"(disk.tip_radius - disk.blade_length) = {c.radius - root:g} m (the "
                        "tips at rest, at casing.radius - clearance, lie beyond the blade "
                        f"roots), got {case.contact.clearance}")


def _check_materials(path, case: Case) -> None:
    """Wave speeds of a solid (in-range moduli and densities whose ratio is not)."""
    for name in ("disk", "casing"):
        sec = getattr(case, name)
        speed = math.sqrt(sec.young / sec.density)
        lo, hi = WAVE_SPEED_RANGE
        if not lo <= speed <= hi:
            raise CaseError(path, f"{name}.young", f"expected a wave speed sqrt(young / "
                            f"density) in [{lo:g}, {hi:g}] m/s (a solid's), got "
                            f"{speed:.3g} m/s from {name}.young = {sec.young:g} and "
                            f"{name}.density = {sec.density:g}")


def kick_runs(case: Case, *, fewest: bool = False) -> float:
    """Runs per speed: 1, with study.kick = "ensemble" its kick_members, or with "threshold"
    the bisection's at most (with ``fewest``: the speed's own run and the bracket's top, where
    a search stops when it is damped there)."""
    st = case.study
    if st.kick == "ensemble":
        return float(st.kick_members)
    if st.kick != "threshold":
        return 1.0
    if fewest:
        return 2.0
    width = max(st.kick_max - st.kick_min, st.kick_tolerance)
    return 1.0 + 2.0 + math.ceil(math.log2(width / st.kick_tolerance))


def check_run_size(path, case: Case, steps: list[float] | None = None,
                   speeds: list[float] | None = None) -> dict:
    """Refuse a sweep whose outputs, time steps or files are absurd, with the estimate.

    ``steps`` are the time steps (s) of the speeds (the simulate stage's run plans,
    contact.plan.plan_run); without them (the case file alone: the step derives from the
    modes) they hold for the longest step a run can take, the passage bound
    (contact.plan.passage_step), so that a refusal is certain. ``speeds`` (rad/s)
    default to the case's (required when they are fractions of Omega_ct). Returns the
    estimate (``steps``, ``output_bytes`` per speed in memory, ``disk_bytes`` of the sweep).
    """
    t, n = case.time, case.disk.n_blades
    speeds = case.speeds() if speeds is None else speeds
    per_step, total_steps, disk, worst = [], 0.0, 0.0, (0.0, None, 0.0)
    for i, w in enumerate(speeds):
        duration = t.max_extension * run_duration(t.revolutions, t.duration, w)  # the cap
        if steps is not None:
            h = steps[i]
        elif t.step > 0:
            h = t.step
        else:  # a lower bound on the number of steps
            h = passage_step(n, w, t.steps_per_passage)
        count = duration / h * kick_runs(case)
        samples = min(duration * t.output_rate, count) + 2
        memory = samples * (2 * n + 7) * 8  # time, q, amplitude, gap, force (float64)
        disk += samples * (2 * n * 4 + 7 * 8)  # gap and force stored as float32
        total_steps += count
        per_step.append(count)
        if memory > worst[0]:
            worst = (memory, w, duration)
    which = "time.duration" if t.duration > 0 else "time.revolutions"
    if worst[0] > MAX_OUTPUT_BYTES:
        raise CaseError(path, which, f"the run at {worst[1]:g} rad/s lasts {worst[2]:.3g} s "
                        f"and would keep {_bytes(worst[0])} of outputs (bound "
                        f"{_bytes(MAX_OUTPUT_BYTES)} per speed); lower {which} or "
                        "time.output_rate")
    if total_steps > MAX_STEPS:
        single = max(per_step) > MAX_STEPS / 10
        key_ = ("time.step" if t.step > 0 else which) if single else \
            ("study.speeds" if case.study.speeds else "study.speed_count")
        raise CaseError(path, key_, f"the sweep would take {total_steps:.3g} time steps "
                        f"({len(speeds)} speeds, about {_hours(total_steps)} at "
                        f"{STEPS_PER_SECOND:.2g} steps/s; bound {MAX_STEPS:.0e}); change "
                        f"{key_}" + ("" if t.step == 0 or key_ == "time.step" else
                                     " or raise time.step"))
    if disk > MAX_SWEEP_BYTES:
        raise CaseError(path, "study.speed_count" if not case.study.speeds else "study.speeds",
                        f"the sweep would write {_bytes(disk)} of results (bound "
                        f"{_bytes(MAX_SWEEP_BYTES)}); fewer speeds, or lower {which} or "
                        "time.output_rate")
    return {"steps": per_step, "output_bytes": worst[0], "disk_bytes": disk}


def check_map_size(path, case: Case, estimates: list[dict]) -> None:
    """Refuse a map whose combinations together are absurd in time steps or result files
    (``estimates``: :func:`check_run_size` of each combination's sweep; an adaptive map's
    coarse speeds, a lower bound), with the estimate, naming study.grid."""
    steps = sum(sum(e["steps"]) for e in estimates)
    disk = sum(e["disk_bytes"] for e in estimates)
    what = (f"{len(estimates)} combinations of {len(case.speed_values())} speeds"
            + (", before bisection" if case.study.adaptive else ""))
    if steps > MAX_STEPS:
        raise CaseError(path, "study.grid", f"the map would take {steps:.3g} time steps "
                        f"({what}; about {_hours(steps)} at {STEPS_PER_SECOND:.2g} steps/s; "
                        f"bound {MAX_STEPS:.0e}); fewer values, speeds or revolutions")
    if disk > MAX_SWEEP_BYTES:
        raise CaseError(path, "study.grid", f"the map would write {_bytes(disk)} of results "
                        f"({what}; bound {_bytes(MAX_SWEEP_BYTES)}); fewer values or speeds, "
                        "or lower time.revolutions or time.output_rate")


def sweep_estimate(basis: str, n_modes: int, steps: list[int], capped: list[int], *,
                   jobs: int, runs: tuple[float, float] = (1.0, 1.0)) -> str | None:
    """The line said before a sweep that may take longer than ANNOUNCE_SECONDS, or None:
    its speeds, its planned time steps (``steps`` per speed at the requested length, up to
    ``capped`` if every run extends to settle; ``runs`` per speed, the fewest and the most: a
    kick search's or ensemble's, made one after another) and a time range on ``jobs``
    workers: every step free at the basis's free rate, the fewest runs, to every step capped
    at its rate in sustained contact, the most runs (:data:`STEP_RATES`; a basis not listed
    takes the full order's). A speed is one worker's: the sweep takes at least its longest
    speed."""
    contact, free = STEP_RATES.get(basis, STEP_RATES["full order"])
    workers = max(1, min(jobs, len(steps)))
    fewest, most_runs = runs
    planned, most = fewest * sum(steps), most_runs * sum(capped)
    low = max(planned / workers, fewest * max(steps)) / free
    high = max(most / workers, most_runs * max(capped)) / contact
    if high < ANNOUNCE_SECONDS:
        return None
    up_to = "" if most <= planned else \
        f", up to {most:.2g} if every run extends to settle" + \
        (" and every kick is run" if most_runs > fewest else "")
    speeds = f"{len(steps)} speed{'s' if len(steps) > 1 else ''}"
    return (f"{speeds} on {basis} ({n_modes} modes): {planned:.2g} time steps"
            f"{up_to}; about {_about(low)} to {_about(high)} on {workers} worker"
            f"{'s' if workers > 1 else ''} (free at {free:.2g} steps/s per worker to "
            f"contact throughout at {contact:.2g}, this project's bench figures)")


def _about(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def _bytes(n: float) -> str:
    if not math.isfinite(n):
        return "more than 1e308 B"
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024


def _hours(steps: float) -> str:
    hours = steps / STEPS_PER_SECOND / 3600
    return f"{hours:.3g} h" if hours < 24 * 365 else f"{hours / 24 / 365:.3g} years"


