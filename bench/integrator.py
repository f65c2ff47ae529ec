"""Benchmark of the contact integrator on the paper's N = 22, k = 4 ROM.

Prints JSON lines (``--json``): steps per second of one run without contact and of one with
sustained contact, for the case's method (the default unless the case sets one) and, with
``--all-methods``, the other two; and, with ``--sweep``, the wall time and peak memory of a
41-speed sweep with ``--jobs`` workers.

    .venv/bin/python bench/integrator.py --json [--all-methods] [--sweep --jobs 2]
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

from contact.integrator import simulate  # noqa: E402
from contact.sweep import RunSettings, derive_pulse, derive_step, run_sweep  # noqa: E402
from modalrub.schema import load_case  # noqa: E402
from rom import read_interface  # noqa: E402

CASE = ROOT / "cases" / "paper-n22-k4"
SPEED = 343.0  # rad/s, near the analytical critical speed of the case (MODEL.md 2)


def _face(case):
    """The case's modal interface, brought up to date by the driver (as `modalrub run
    CASE --until rom` would)."""
    from modalrub import driver

    with contextlib.redirect_stdout(sys.stderr):  # stdout is for the JSON lines
        code = driver.run_case(case, until="rom", progress=False)
    if code != 0:
        raise SystemExit(f"{case.directory}: could not build the modal interface")
    return read_interface(case.out / "rom.npz")


def _steps_per_second(face, settings: RunSettings, *, reach: float, hold: bool,
                      duration: float) -> dict:
    """One timed run at SPEED. ``hold``: the force on q_c1 lasts the whole run, with the
    amplitude whose static casing deflection is ``reach`` clearances (F = reach g0 omega_c^2
    / alpha_c): the casing is held against the passing blades, contact lasts all run;
    otherwise the case's pulse scaled to a free response of ``reach`` clearances."""
    s = dataclasses.replace(settings, pulse_reach=reach, pulse_amplitude=0.0)
    h = derive_step(face, s, SPEED)
    if hold:
        omega, alpha = face.casing.omega[0], abs(face.casing.radial[:, 0]).max()
        force, pulse_duration = reach * s.clearance * omega**2 / alpha, duration
    else:
        force, pulse_duration = derive_pulse(face, s), s.pulse_duration
    kw = dict(speed=SPEED, clearance=s.clearance, friction=s.friction, method=s.method,
              step=h, output_rate=s.output_rate, pulse_amplitude=force,
              pulse_duration=pulse_duration, divergence_amplitude=1.0,
              penalty_stiffness=s.penalty_stiffness)
    simulate(face, duration=10 * h, **kw)  # compile / load the cached kernel
    t0 = time.perf_counter()
    run = simulate(face, duration=duration, **kw)
    wall = time.perf_counter() - t0
    st = run.stats
    return {"steps_per_second": st["steps"] / wall, "steps": st["steps"], "step": h,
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
    args = p.parse_args(argv)
    case = load_case(CASE)
    face = _face(case)
    from modalrub.stages.simulate import settings as case_settings
    base = case_settings(case)
    if args.output_rate > 0:
        base = dataclasses.replace(base, output_rate=args.output_rate)
    methods = [base.method] + ([m for m in ("lagrange", "lcp", "penalty") if m != base.method]
                               if args.all_methods else [])
    lines = []
    for method in methods:
        s = dataclasses.replace(base, method=method)
        # no blade touches: the pulse drives the casing to half the clearance
        free = _steps_per_second(face, s, reach=0.5, hold=False, duration=20.0)
        # sustained contact: the casing held under the blades by a static force worth five
        # clearances of deflection (with the default lcp, a blade touches in every step)
        rub = _steps_per_second(face, s, reach=5.0, hold=True, duration=5.0)
        for label, res in (("no_contact", free), ("contact", rub)):
            lines.append({"case": case.name, "method": method, "run": label,
                          "default_method": method == base.method,
                          "output_rate": base.output_rate, **res})
    if args.sweep:
        speeds = [300.0 + 2.5 * i for i in range(41)]
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_sweep(face, base, speeds, directory=tmp, jobs=args.jobs)
            wall = time.perf_counter() - t0
        peak_self = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        peak_children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        lines.append({"case": case.name, "method": base.method, "run": "sweep",
                      "speeds": len(speeds), "jobs": args.jobs, "wall_seconds": wall,
                      "revolutions": base.revolutions,
                      "peak_memory_mib": max(peak_self, peak_children)})
    for line in lines:
        print(json.dumps(line))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
