"""Benchmark of the contact integrator on the paper's N = 22, k = 4 case.

Prints JSON lines (``--json``), one per run, with ``model``, ``basis``, ``method``, ``run``
("no_contact" or "contact") and ``steps_per_second``: one run without contact and one with
sustained contact, on the case's modal interface (its ``[rom]`` basis) or, with ``--model
beam-full``, on the full-order reference (every beam mode); ``--basis KIND --max-frequency
W`` times another basis; ``--all-methods`` adds the other two contact treatments; ``--sweep``
the wall time and peak memory of a sweep of the case's speeds with ``--jobs`` workers.
The free run's line also gives ``floor_steps_per_second``, a minimal compiled loop of the
same scheme on the same modes, step and outputs (the recurrence, the norms that tell no blade
can touch, the pair coordinates and the largest radial displacement at each output), timed in
the same process, and ``of_floor``, the run's steps/s over it.

    .venv/bin/python bench/integrator.py --json [--model beam-full] [--basis family]
        [--all-methods] [--sweep --jobs 2] [--scheme exact --steps-per-passage 400]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from contact.integrator import Integration, simulate  # noqa: E402
from contact.plan import METHODS, RunSettings, make_plan, pulse_amplitude, time_step  # noqa: E402
from contact.sweep import run_sweep  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from rom import BASIS_KINDS, build_interface, full_interface, read_interface, read_modes  # noqa: E402

CASE = ROOT / "cases" / "paper-n22-k4"
SPEED = 343.0  # rad/s, near the analytical critical speed of the case (docs/model.md 2)


def _face(case, *, model: str, basis: str | None, max_frequency: float):
    """The modal interface: the case's, brought up to date by the driver (as `modalrub run
    CASE --until rom` would), or the full order / another basis from its modes files."""
    from modalrub import driver

    with contextlib.redirect_stdout(sys.stderr):  # stdout is for the JSON lines
        code = driver.run_case(case, until="rom", progress=False)
    if code != 0:
        raise SystemExit(f"{case.directory}: could not build the modal interface")
    if model == "beam-full" or basis is not None:
        from modalrub.stages import modes
        dm = [read_modes(p) for p in modes.outputs(case)]
        if model == "beam-full":
            return full_interface(*dm)
        return build_interface(*dm, basis=basis, max_frequency=max_frequency)
    return read_interface(case.out / "rom.npz")


@njit(cache=True)
def _floor_loop(n_steps, every, amod, c1, c2, q, qp, qn, bound, g0, to_pair, casing, disk, mc,
                out):
    """The least a free run of the same scheme does: each mode's recurrence, the norms that
    tell no blade can touch, and at every ``every``-th step the pair coordinates and the
    largest radial displacement of the casing's points and of the blade tips (dense rows)."""
    m = q.shape[0]
    k = 0
    near = 0
    for step in range(n_steps):
        if step % every == 0 and k < out.shape[0]:
            for r in range(4):
                s = 0.0
                for l in range(m):
                    s += to_pair[r, l] * q[l]
                out[k, r] = s
            top = 0.0
            for i in range(casing.shape[0]):
                s = 0.0
                for l in range(mc):
                    s += casing[i, l] * q[l]
                top = max(top, abs(s))
            for j in range(disk.shape[0]):
                s = 0.0
                for l in range(m - mc):
                    s += disk[j, l] * q[mc + l]
                top = max(top, abs(s))
            out[k, 4] = top
            k += 1
        for l in range(m):
            qn[l] = amod[l] * (c1[l] * q[l] + c2[l] * qp[l])
        nc = 0.0
        nd = 0.0
        for l in range(mc):
            nc += qn[l] * qn[l]
        for l in range(mc, m):
            nd += qn[l] * qn[l]
        if bound[0] * np.sqrt(nc) + bound[1] * np.sqrt(nd) >= g0:
            near += 1  # a blade could touch: the floor counts it, and goes on
        for l in range(m):
            qp[l] = q[l]
            q[l] = qn[l]
    return k, near


def _floor(face, plan, steps: int) -> float:
    """Steps/s of :func:`_floor_loop` on the run's own modes, step and output interval, from
    the run's start (the yardstick of the free run)."""
    run = Integration(face, plan)
    md, st = run.modes, run.work.state
    casing = np.ascontiguousarray(run.face.casing.radial, dtype=float)
    disk = np.ascontiguousarray(run.face.disk.radial, dtype=float)
    every = plan.output_every
    out = np.zeros((steps // every + 2, 5))
    args = (md.amod, md.c1, md.c2, st.q.copy(), st.qp.copy(), np.zeros_like(st.q),
            run.schedule.bound, plan.clearance, run._to_pair, casing, disk, md.n_casing, out)
    _floor_loop(10, every, *args)  # compile / load
    t0 = time.perf_counter()
    _floor_loop(steps, every, *args)
    return steps / (time.perf_counter() - t0)


def _steps_per_second(face, settings: RunSettings, *, reach: float, hold: bool,
                      duration: float) -> dict:
    """One timed run at SPEED. ``hold``: the force on q_c1 lasts the whole run, with the
    amplitude whose static casing deflection is ``reach`` clearances (F = reach g0 omega_c^2
    / alpha_c): the casing is held against the passing blades, contact lasts all run;
    otherwise the case's pulse scaled to a free response of ``reach`` clearances."""
    s = dataclasses.replace(settings, pulse_reach=reach, pulse_amplitude=0.0)
    h = time_step(face, s, SPEED)
    if hold:
        omega, alpha = face.pair_omega[0], face.pair_alpha[0]
        force, pulse_duration = reach * s.clearance * omega**2 / alpha, duration
    else:
        force, pulse_duration = pulse_amplitude(face, s), s.pulse_duration
    kw = dict(speed=SPEED, clearance=s.clearance, friction=s.friction, method=s.method,
              step=h, output_rate=s.output_rate, pulse_amplitude=force,
              pulse_duration=pulse_duration, divergence_amplitude=1.0,
              penalty_stiffness=s.penalty_stiffness, scheme=s.scheme)
    simulate(face, make_plan(face, duration=10 * h, **kw))  # compile / load the kernel
    t0 = time.perf_counter()
    run = simulate(face, make_plan(face, duration=duration, **kw))
    wall = time.perf_counter() - t0
    st = run.stats
    extra = {}
    if not hold:  # the free run against the least a loop of its scheme does
        floor = _floor(face, make_plan(face, duration=duration, **kw), int(st["steps"]))
        extra = {"floor_steps_per_second": floor,
                 "of_floor": st["steps"] / wall / floor}
    return {"steps_per_second": st["steps"] / wall, **extra, "steps": st["steps"], "step": h,
            "contact_fraction": st["contact_steps"] / max(st["steps"], 1),
            "blades_in_contact_per_contact_step":
                st["blade_contact_steps"] / max(st["contact_steps"], 1),
            "status": run.status}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print JSON lines only")
    p.add_argument("--all-methods", action="store_true", help="also the other two methods")
    p.add_argument("--sweep", action="store_true", help="time a 41-speed sweep")
    p.add_argument("--jobs", type=int, default=2, help="workers of the sweep")
    p.add_argument("--output-rate", type=float, default=0.0,
                   help="output rate (Hz) of the timed runs; 0: the case's")
    p.add_argument("--model", choices=("case", "beam-full"), default="case",
                   help="the case's modal interface, or the full-order reference")
    p.add_argument("--basis", choices=BASIS_KINDS,
                   default=None, help="another basis than the case's")
    p.add_argument("--max-frequency", type=float, default=1e4,
                   help="rad/s, size of --basis (rom.max_frequency)")
    p.add_argument("--scheme", choices=("central", "exact"), default="central",
                   help="the time scheme (time.scheme)")
    p.add_argument("--steps-per-passage", type=int, default=0,
                   help="time.steps_per_passage (0: the case's)")
    p.add_argument("--duration", type=float, default=0.0,
                   help="s of the timed contact run (default: 5 s, 0.5 s for beam-full)")
    args = p.parse_args(argv)
    case = load_case(CASE)
    face = _face(case, model=args.model, basis=args.basis, max_frequency=args.max_frequency)
    model = "beam-full" if args.model == "beam-full" else case.model.type
    rub_duration = args.duration or (0.5 if face.n_modes > 100 else 5.0)
    from modalrub.stages.simulate import settings as case_settings
    base = case_settings(case)
    if args.output_rate > 0:
        base = dataclasses.replace(base, output_rate=args.output_rate)
    base = dataclasses.replace(base, scheme=args.scheme)
    if args.steps_per_passage > 0:
        base = dataclasses.replace(base, steps_per_passage=args.steps_per_passage)
    methods = [base.method] + ([m for m in METHODS if m != base.method]
                               if args.all_methods else [])
    lines = []
    for method in methods:
        s = dataclasses.replace(base, method=method)
        # no blade touches: the pulse drives the casing to half the clearance
        free = _steps_per_second(face, s, reach=0.5, hold=False, duration=4 * rub_duration)
        # sustained contact: the casing held under the blades by a static force worth two
        # clearances of deflection (blades touch in most steps; five clearances make the
        # richer bases diverge within the run)
        rub = _steps_per_second(face, s, reach=2.0, hold=True, duration=rub_duration)
        for label, res in (("no_contact", free), ("contact", rub)):
            lines.append({"case": case.name, "model": model, "basis": face.basis,
                          "modes": face.n_modes, "method": method, "run": label,
                          "scheme": base.scheme,
                          "default_method": method == base.method,
                          "output_rate": base.output_rate, **res})
    if args.sweep:
        speeds = list(case.speeds())
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_sweep(face, base, speeds, directory=tmp, jobs=args.jobs)
            wall = time.perf_counter() - t0
        peak_self = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        peak_children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        lines.append({"case": case.name, "model": model, "basis": face.basis,
                      "modes": face.n_modes, "method": base.method, "run": "sweep",
                      "scheme": base.scheme, "step": time_step(face, base, speeds[0]),
                      "speeds": len(speeds), "jobs": args.jobs, "wall_seconds": wall,
                      "revolutions": base.revolutions,
                      "peak_memory_mib": max(peak_self, peak_children)})
    for line in lines:
        print(json.dumps(line))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
