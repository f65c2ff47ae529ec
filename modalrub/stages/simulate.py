"""The ``simulate`` stage: the speed sweep with blade-tip contact, out/sim/.

It integrates the modal interface of out/rom.npz, whatever its basis (the full-order
reference included: the rom stage writes every mode for ``model = "beam-full"``); with
``rom.basis = "auto"`` on the beam model, the full order built from the modes files, at every
speed or as the check of out/rom.npz's basis (contact.checked).
"""

from __future__ import annotations

import dataclasses
import errno
import math
import shutil
import sys

from contact import guard, simulation_filename
from contact.plan import RunSettings, SchemeUnfit, StepTooLarge, base_steps, plan_run
from contact.results import write_sweep
from contact.sweep import KickEnsemble, KickSearch, run_sweep
from modalrub.checks import check_rim_speed, check_run_size, kick_runs, sweep_estimate
from modalrub.errors import CaseError
from modalrub.schema import Case
from modalrub.stages import Stage, modes, rom
from rom import read_interface


def outputs(case: Case):
    sim = case.out / "sim"
    return [sim / simulation_filename(i) for i in range(len(case.speed_values()))] + \
        [sim / "sweep.npz"]


def speeds(case: Case, face) -> tuple[float, ...]:
    """The case's speeds in rad/s; fractions of Omega_ct (``study.speed_unit = "critical"``)
    are scaled by the interface's critical speed (its pairs' frequencies)."""
    return case.speeds(face.critical_speed)


def checks_reference(case: Case) -> bool:
    """Whether the sweep's verdicts come from, or are checked against, the full order:
    rom.basis = "auto" on the beam model (a study grid's points are the rom stage's basis)."""
    return case.rom.basis == "auto" and case.model.type == "beam" and not case.study.grid


def unchecked_reason(case: Case) -> str | None:
    """Why the sweep's verdicts are the basis's alone, unchecked (None: they are the full
    order's, or checked against it)."""
    if case.model.type == "beam-full" or checks_reference(case):
        return None
    if case.model.type == "fem":
        return ("the 2D model has no converged reference to check against (its richer basis "
                "agrees with Craig-Bampton at 8 of 13 speeds of the validation set, "
                "docs/contact.md 2.7)")
    if case.study.grid:
        return ("a case with a study grid: its sweep and its map's points are the basis's "
                "alone (rom.basis = \"auto\" checks a case without a grid)")
    return (f"rom.basis = {case.rom.basis!r} is not checked against the full order "
            "(rom.basis = \"auto\", the default, is; where this basis disagrees with it: "
            "docs/contact.md 2.7)")


def inputs(case: Case):
    # rom.basis = "auto" checks against the full order, built from the modes files
    return rom.outputs(case) + (modes.outputs(case) if checks_reference(case) else [])


REFERENCE_STEPS_PER_PASSAGE = 800
"""The full order's resolution as the check of rom.basis = "auto": with the exact propagator
it gives the central scheme's verdicts at its stability-bound step (docs/contact.md 2.6)."""


def reference_settings(case: Case) -> RunSettings:
    """The run settings of the full order of rom.basis = "auto": the exact propagator at
    REFERENCE_STEPS_PER_PASSAGE, or, with the penalty law (whose contact stiffness is
    explicit), the case's central scheme at the full order's own stability limit."""
    if case.contact.method == "penalty":
        return dataclasses.replace(settings(case), scheme="central")
    return dataclasses.replace(
        settings(case), scheme="exact", step=0.0,
        steps_per_passage=max(REFERENCE_STEPS_PER_PASSAGE, case.time.steps_per_passage))


def settings(case: Case) -> RunSettings:
    """The run settings of a case (its contact, excitation, time and study keys)."""
    c, e, t, s = case.contact, case.excitation, case.time, case.study
    return RunSettings(clearance=c.clearance, friction=c.friction, method=c.method,
                       penalty_stiffness=c.penalty_stiffness,
                       lcp_iterations=c.lcp_iterations, step=t.step, safety=t.safety,
                       steps_per_passage=t.steps_per_passage, revolutions=t.revolutions,
                       duration=t.duration, output_rate=t.output_rate,
                       pulse_amplitude=e.pulse_amplitude, pulse_reach=e.pulse_reach,
                       pulse_duration=e.pulse_duration,
                       divergence_amplitude=s.divergence_amplitude, model=case.model.type,
                       scheme=t.scheme, max_extension=t.max_extension)


def check(case: Case, face, run: RunSettings) -> list:
    """Refuse, before anything runs, a sweep that is absurd in steps, memory or disk, or whose
    pulse is not a finite force (CaseError naming the key; OSError for a disk too full).
    Returns the speeds' run plans (contact.plan.plan_run)."""
    swept = speeds(case, face)
    check_rim_speed(case.path, case, swept)  # at load too, unless the speeds are relative
    try:
        plans = [plan_run(face, run, w) for w in swept]
    except StepTooLarge as err:  # a given time.step above the basis's limit: the input's
        raise CaseError(case.path, "time.step", str(err)) from None
    except SchemeUnfit as err:  # time.scheme = "exact" on a basis or law it cannot take
        raise CaseError(case.path, "time.scheme", str(err)) from None
    estimate = check_run_size(case.path, case, [p.step for p in plans], list(swept))
    pulse = plans[0].pulse_amplitude
    if not (math.isfinite(pulse) and pulse > 0):
        key = "excitation.pulse_amplitude" if run.pulse_amplitude > 0 else \
            "excitation.pulse_reach"
        raise CaseError(case.path, key, f"the pulse on q_c1 would be {pulse:g} N (not a finite "
                        "force > 0)")
    sim = case.out / "sim"
    sim.mkdir(parents=True, exist_ok=True)
    free = shutil.disk_usage(sim).free
    if estimate["disk_bytes"] > free:
        raise OSError(errno.ENOSPC, f"the sweep needs about "
                      f"{estimate['disk_bytes'] / 2**20:.3g} MiB of disk, "
                      f"{free / 2**20:.3g} MiB free")
    return plans


def announce(case: Case, face, run: RunSettings, plans: list, jobs: int,
             then: str = "") -> None:
    """Say on stderr, before a sweep that may be long starts, its planned steps and a time
    range (modalrub.checks.sweep_estimate); ``then``: what follows it."""
    basis = "full order" if face.model == "beam-full" else face.basis
    line = sweep_estimate(basis, face.n_modes, [base_steps(p, run) for p in plans],
                          [p.n_steps for p in plans], jobs=jobs,
                          runs=(kick_runs(case, fewest=True), kick_runs(case)))
    if line is not None:
        print(f"simulate: {line}{then}", file=sys.stderr, flush=True)


def kick(case: Case) -> dict:
    """run_sweep's kick search of study.kick = "threshold", or its ensemble of "ensemble" ({}
    for a single kick)."""
    st = case.study
    if st.kick == "ensemble":
        return {"kick": KickEnsemble(spread=st.kick_spread, members=st.kick_members)}
    if st.kick != "threshold":
        return {}
    return {"kick": KickSearch(low=st.kick_min, high=st.kick_max, tolerance=st.kick_tolerance)}


def resume_key(case: Case) -> str:
    """What a speed's run depends on besides its settings (contact.sweep.run_sweep's resume):
    the stage's input files and its code, so that an interrupted sweep goes on where it
    stopped and a changed input or code runs every speed again."""
    from rom.files import content_digest

    return content_digest(STAGE.code_digest().encode(),
                          *(p.read_bytes() for p in inputs(case)))


def run(case: Case, *, jobs: int = 1, progress: bool = False,
        scheduler: str | None = None) -> dict:
    """The sweep on ``jobs`` local processes, or on the Dask scheduler at ``scheduler``; the
    speeds an interrupted run of the same sweep finished are kept (contact.sweep.run_sweep's
    resume)."""
    face = read_interface(rom.outputs(case)[0])
    plans = check(case, face, settings(case))
    engine = None
    if scheduler is not None:
        from contact.engine import DaskEngine
        engine = DaskEngine(scheduler, jobs)
    try:
        how = {"jobs": jobs, "progress": progress, "engine": engine,
               "resume": resume_key(case)}
        if checks_reference(case):
            sweep = _checked(case, face, plans, **how)
        else:
            announce(case, face, settings(case), plans, jobs)
            sweep = run_sweep(face, settings(case), speeds(case, face),
                              directory=case.out / "sim", **how, **kick(case))
    finally:
        if engine is not None:
            engine.close()
    if sweep.info.get("resumed"):
        print(f"simulate: {sweep.info['resumed']} of {len(sweep)} speeds kept from "
              "an earlier run of this sweep (same inputs, code and settings)", file=sys.stderr)
    lines = guard.sweep_warnings(sweep.omega, sweep.solver_failures, sweep.info)
    for line in lines:  # the atlas's failing regions, and the solver's failures
        print(line, file=sys.stderr)
    # each row's speed in critical units too, Omega / Omega_ct (the k pair's, analytic)
    rows = [dict(r.summary(), omega_ratio=r.omega / face.critical_speed) for r in sweep.rows()]
    out = {"sweep": rows,
           "critical_speed_numerical": sweep.critical_speed_numerical,
           "warnings": lines,
           # what the sweep was computed with, for show (the case may change after)
           "run_settings": {"method": case.contact.method, "friction": case.contact.friction,
                            "revolutions": case.time.revolutions,
                            "pulse_reach": case.excitation.pulse_reach}}
    if "group_frequencies" in sweep.info:  # the coincidences around the swept speeds
        from rom.coincidence import in_range
        out["coincidences"] = [dataclasses.asdict(c) for c in in_range(
            sweep.info["group_frequencies"], face.n_blades, sweep.omega.tolist())]
    if "verdicts" not in sweep.info and (why := unchecked_reason(case)) is not None:
        # said in sweep.npz too, which the report reads
        sweep.info["verdicts"] = {"route": "unchecked", "cheap": face.basis, "reason": why}
        write_sweep(case.out / "sim" / "sweep.npz", sweep)
    if "verdicts" in sweep.info:
        out["verdicts"] = sweep.info["verdicts"]
    return out


def _checked(case: Case, face, plans: list, **how):
    """rom.basis = "auto" on the beam model: the full order at every speed when it needs at
    most rom.auto_direct_ratio times the basis's steps, else the sweep on the basis checked
    against it (contact.checked); ``plans``: the basis's run plans (:func:`check`)."""
    from contact.checked import checked_sweep, direct_sweep
    from rom import full_interface, read_modes

    reference = full_interface(*(read_modes(p) for p in modes.outputs(case)))
    ref = reference_settings(case)
    reference_plans = check(case, reference, ref)
    swept = speeds(case, face)
    scheme = (f"exact propagator, {ref.steps_per_passage} steps per passage"
              if ref.scheme == "exact" else "central differences")
    names = (face.basis, f"full order ({reference.n_modes} modes, {scheme})")
    ratio = step_ratio(reference_plans, plans)
    note = {"step_ratio": ratio, "direct_ratio": case.rom.auto_direct_ratio}
    jobs = how["jobs"]
    if ratio <= case.rom.auto_direct_ratio:
        announce(case, reference, ref, reference_plans, jobs)
        return direct_sweep(reference, ref, swept, directory=case.out / "sim", names=names,
                            note=note, **how, **kick(case))
    if list(swept) != sorted(swept):
        raise CaseError(case.path, "study.speeds", "expected ascending speeds with "
                        "rom.basis = 'auto' when it checks the basis (a speed's neighbours "
                        f"are checked: the full order needs {ratio:.3g} times its steps, more "
                        f"than rom.auto_direct_ratio = {case.rom.auto_direct_ratio:g})")
    announce(case, face, settings(case), plans, jobs,
             then="; then the full order at the speeds it checks")
    return checked_sweep(face, reference, settings(case), ref, swept,
                         directory=case.out / "sim", tolerance=case.rom.auto_tolerance,
                         names=names, note=note, **how, **kick(case))


def step_ratio(reference_plans: list, plans: list) -> float:
    """How many times the basis's steps the full order needs over the sweep (the planned
    steps of every speed's run, extensions included; the speeds' run plans of each, the same
    speeds: the two interfaces share the pairs that set Omega_ct)."""
    return sum(p.n_steps for p in reference_plans) / sum(p.n_steps for p in plans)


STAGE = Stage(name="simulate", sections=("model", "rom", "rom.auto", "contact",
                                         "excitation", "time", "study"),
              packages=("rom", "contact"), inputs=inputs, outputs=outputs, run=run,
              distributed=True)
