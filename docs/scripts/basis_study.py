"""Speed against accuracy of the reduced bases: verdict per speed against the full order.

For one case (its geometry and contact keys), every basis configuration in CONFIGS and the
full-order reference ("full": every beam mode) run the same speeds with the same settings
(revolutions, friction, pulse); each run records its motion, contact fraction, tail
amplitude, confidence and CPU seconds. Results are cached in the JSON file given by --out
(one entry per configuration and speed), so a rerun computes only what is missing.

    .venv/bin/python docs/scripts/basis_study.py --case cases/paper-n22-k4 --friction 0.1 \\
        --revolutions 50 --out docs/data/basis-n22-k4-mu0.1.json [--only full] [--jobs 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from contact.sweep import run_speed  # noqa: E402
from modalrub import driver  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.stages import modes  # noqa: E402
from modalrub.stages.simulate import settings as case_settings  # noqa: E402
from rom import build_interface, full_interface, read_modes  # noqa: E402

# (name, basis kind, max_frequency rad/s, contact method); "full" is the reference. The
# pair runs with "lcp", its most accurate treatment (docs/contact.md); every other basis with
# "lagrange", which without a physical flexibility block is the basis's exact multipliers
CONFIGS = [("full", "cutoff", math.inf, "lagrange"), ("pair", "pair", 0.0, "lcp"),
           ("pair-lagrange", "pair", 0.0, "lagrange")] + \
    [(f"cutoff-{c:g}", "cutoff", c, "lagrange") for c in (3e3, 1e4, 3e4, 1e5, 3e5)] + \
    [(f"family-{c:g}", "family", c, "lagrange") for c in (1e4, 1e5, math.inf)] + \
    [(f"craig-bampton-{c:g}", "craig-bampton", c, "lagrange") for c in (0.0, 1e4, 3e4)]

_FACES = {}


def _face(case_dir: str, kind: str, cut: float):
    key = (case_dir, kind, cut)
    if key not in _FACES:
        case = load_case(case_dir)
        dm = [read_modes(p) for p in modes.outputs(case)]
        if math.isinf(cut) and kind == "cutoff":
            _FACES[key] = full_interface(*dm)
        elif kind == "craig-bampton":
            _FACES[key] = build_interface(*dm, basis=kind, fixed_interface_frequency=cut)
        else:
            _FACES[key] = build_interface(*dm, basis=kind, max_frequency=cut)
    return _FACES[key]


def _one(args):
    case_dir, name, kind, cut, method, speed, over, step_scale = args
    case = load_case(case_dir)
    face = _face(case_dir, kind, cut)
    # a fixed length (the tables of docs/contact.md 2 were computed so): max_extension 1
    s = dataclasses.replace(case_settings(case), method=method, max_extension=1.0, **over)
    from contact.plan import time_step
    h = time_step(face, s, speed) * step_scale
    t0 = time.process_time()
    r = run_speed(face, s, speed, step=h)
    cpu = time.process_time() - t0
    st = r.stats
    return name, speed, {"motion": r.motion, "contact_fraction": st["contact_fraction"],
                         "tail_amplitude": st["tail_amplitude"],
                         "tail_contact": st["tail_contact"],
                         "growth_rate": st["growth_rate"], "confidence": st["confidence"],
                         "reason": st["confidence_reason"], "cpu_seconds": cpu,
                         "steps": st["steps"], "step": r.step, "modes": face.n_modes,
                         "status": r.status, "method": method,
                         "max_penetration": st["max_penetration"]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", required=True)
    p.add_argument("--friction", type=float, required=True)
    p.add_argument("--revolutions", type=float, default=50.0)
    p.add_argument("--speeds", default="", help="start:stop:count (default: the case's)")
    p.add_argument("--out", required=True)
    p.add_argument("--only", nargs="*", default=None, help="configuration names")
    p.add_argument("--step-scale", type=float, default=1.0, help="h / derived h")
    p.add_argument("--pulse-reach", type=float, default=0.0,
                   help="excitation.pulse_reach (0: the case's)")
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args(argv)
    case = load_case(a.case)
    if driver.run_case(case, until="modes", progress=False) != 0:
        raise SystemExit(f"{a.case}: the modes stage failed")
    if a.speeds:
        lo, hi, n = a.speeds.split(":")
        speeds = [float(lo) + i * (float(hi) - float(lo)) / (int(n) - 1) for i in range(int(n))]
    else:
        speeds = list(case.speeds())
    out = Path(a.out)
    data = json.loads(out.read_text()) if out.exists() else {}
    data.setdefault("settings", {"case": case.name, "friction": a.friction,
                                 "revolutions": a.revolutions, "step_scale": a.step_scale})
    runs = data.setdefault("runs", {})
    over = {"friction": a.friction, "revolutions": a.revolutions}
    if a.pulse_reach > 0:
        over["pulse_reach"] = a.pulse_reach
        data["settings"]["pulse_reach"] = a.pulse_reach
    todo = [(str(case.directory), n, k, c, meth, w, over, a.step_scale)
            for n, k, c, meth in CONFIGS
            if a.only is None or n in a.only for w in speeds
            if f"{w:g}" not in runs.get(n, {})]
    print(f"{len(todo)} runs to do", file=sys.stderr)
    with ProcessPoolExecutor(max_workers=min(a.jobs, os.cpu_count() or 1)) as pool:
        futures = [pool.submit(_one, t) for t in todo]
        for i, fut in enumerate(as_completed(futures)):
            name, speed, row = fut.result()
            runs.setdefault(name, {})[f"{speed:g}"] = row
            tmp = out.with_suffix(".tmp")
            tmp.write_text(json.dumps(data, indent=1, sort_keys=True))
            os.replace(tmp, out)
            print(f"[{i + 1}/{len(todo)}] {name} {speed:g}: {row['motion']} "
                  f"{row['contact_fraction']:.3f} {row['cpu_seconds']:.1f}s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
