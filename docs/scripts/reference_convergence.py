"""The full-order reference's own convergence, and the default basis against it.

The beam model at every mode ("beam-full") on a case's speeds, in several discretisations:
the paper's mesh (10 blade nodes, 40 casing elements) with the central scheme at its
stability-bound step and with the exact propagator (docs/contact.md 1) at 400, 800 and 1600
steps per blade passage, and finer meshes (20 blade nodes; 80 casing elements) with the exact
propagator at 400 and 800 per passage; the default basis (craig-bampton, no fixed-interface modes,
the central scheme) is the model judged against them. Each run gives three answers:

- ``fixed``: the class of one run of a fixed length (time.max_extension = 1);
- ``settled``: the class once it settles (time.max_extension, contact.sweep.settle);
- the kick threshold's bracket, in clearances (study.kick = "threshold", when --kick).

Results are cached in --out (JSON lines, one per configuration and speed), so that a rerun
computes only what is missing.

    .venv/bin/python docs/scripts/reference_convergence.py --case cases/paper-n22-k4 \\
        --speeds 310 325 335 345 355 --revolutions 50 --out docs/data/reference-k4.jsonl \\
        [--kick] [--jobs 2] [--only NAME ...] [--set KEY=VALUE ...] [--settled-only]
        [--table fixed|settled|kick]

One --out file per case and --set: the cache is keyed by configuration, speed, revolutions,
friction and whether the kick was searched.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from contact.plan import time_step  # noqa: E402
from contact.sweep import KickSearch, run_speed  # noqa: E402
from modalrub.grids import override  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.stages._modes_beam import compute  # noqa: E402
from modalrub.stages.simulate import settings as case_settings  # noqa: E402
from rom import build_interface, full_interface  # noqa: E402

# name: (case keys, basis ("full" or a rom basis), time scheme, steps per blade passage; 0:
# the case's own derived step, the stability bound for the full order's central scheme)
CONFIGS = {
    "full-central": ({}, "full", "central", 0),
    "full-exact-400": ({}, "full", "exact", 400),
    "full-exact-800": ({}, "full", "exact", 800),
    "full-blade20-exact-400": ({"beam.blade_nodes": 20}, "full", "exact", 400),
    "full-casing80-exact-400": ({"beam.casing_elements": 80}, "full", "exact", 400),
    "full-blade20-exact-800": ({"beam.blade_nodes": 20}, "full", "exact", 800),
    "full-casing80-exact-800": ({"beam.casing_elements": 80}, "full", "exact", 800),
    "full-exact-1600": ({}, "full", "exact", 1600),
    "default": ({}, "craig-bampton", "central", 0),
}
KICK = KickSearch(low=1.0, high=4.0, tolerance=0.25)

_FACES: dict = {}


def _case(case_dir: str, keys: dict):
    case = load_case(case_dir)
    return override(case, keys) if keys else case


def _face(case_dir: str, keys: dict, basis: str):
    key = (case_dir, tuple(sorted(keys.items())), basis)
    if key not in _FACES:
        case = _case(case_dir, keys)
        modes = compute(case)
        _FACES[key] = full_interface(*modes) if basis == "full" else \
            build_interface(*modes, basis=basis)
    return _FACES[key]


def one(task) -> dict:
    """One configuration at one speed: the fixed-length (unless ``settled_only``) and settled
    classes (and the kick threshold with ``kick``)."""
    case_dir, name, speed, revolutions, friction, kick, sets, settled_only = task
    keys, basis, scheme, per_passage = CONFIGS[name]
    keys = {**keys, **sets}
    face = _face(case_dir, keys, basis)
    s = dataclasses.replace(case_settings(_case(case_dir, keys)), revolutions=revolutions,
                            friction=friction, scheme=scheme)
    if per_passage:
        s = dataclasses.replace(s, steps_per_passage=per_passage)
    h = time_step(face, s, speed)
    row = {"config": name, "omega": speed, "revolutions": revolutions, "friction": friction,
           "step": h, "modes": face.n_modes, "case": Path(case_dir).name, "set": sets}
    if not settled_only:
        t0 = time.process_time()
        fixed = run_speed(face, dataclasses.replace(s, max_extension=1.0), speed)
        row.update(fixed=fixed.motion, fixed_contact_fraction=fixed.stats["contact_fraction"],
                   fixed_cpu=time.process_time() - t0)
    t0 = time.process_time()
    settled = run_speed(face, s, speed, kick=KICK if kick else None)
    row.update(settled=settled.motion, settled_revolutions=settled.stats["revolutions"],
               settled_confidence=settled.stats["confidence"],
               settled_cpu=time.process_time() - t0)
    if kick:
        row.update(kick_low=_finite(settled.stats["kick_low"]),
                   kick_high=_finite(settled.stats["kick_high"]),
                   kick_runs=settled.stats["kick_runs"])
    return row


def _finite(x):
    return None if x is None or not math.isfinite(x) else float(x)


_ABBREV = {"damped": "d", "sustained": "S", "divergent": "D", "permanent_contact": "P"}


def table(rows: list[dict], answer: str) -> str:
    """Markdown: one line per speed, one column per configuration, the ``answer``'s class
    ("fixed" or "settled", abbreviated d / S / D / P), or the kick bracket ("kick")."""
    configs = [c for c in CONFIGS if any(r["config"] == c for r in rows)]
    speeds = sorted({r["omega"] for r in rows})
    cell = {(r["config"], r["omega"]): r for r in rows}

    def text(r):
        if r is None or (answer != "kick" and answer not in r):
            return ""
        if answer != "kick":
            return _ABBREV[r[answer]]
        low, high = r.get("kick_low"), r.get("kick_high")
        return "-" if "kick_runs" not in r else \
            (f"> {low:g}" if high is None else f"<= {high:g}" if low is None
             else f"{low:g}-{high:g}")

    out = ["| Omega (rad/s) | " + " | ".join(configs) + " |",
           "|---|" + "---|" * len(configs)]
    for w in speeds:
        out.append(f"| {w:g} | " + " | ".join(text(cell.get((c, w))) for c in configs) + " |")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default=str(ROOT / "cases" / "paper-n22-k4"))
    p.add_argument("--speeds", type=float, nargs="+", required=True)
    p.add_argument("--revolutions", type=float, default=50.0)
    p.add_argument("--friction", type=float, default=0.1)
    p.add_argument("--out", required=True)
    p.add_argument("--kick", action="store_true")
    p.add_argument("--set", nargs="+", default=[], metavar="KEY=VALUE",
                   help="case keys (numbers) for every configuration, e.g. "
                        "excitation.pulse_reach=3")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--settled-only", action="store_true",
                   help="only the settled class (no fixed-length run)")
    p.add_argument("--only", nargs="+", choices=sorted(CONFIGS))
    p.add_argument("--table", choices=("fixed", "settled", "kick"),
                   help="print the cached rows of --out as markdown and stop")
    a = p.parse_args(argv)
    out = Path(a.out)
    sets = {k: float(v) for k, v in (kv.split("=", 1) for kv in a.set)}
    if a.table:
        rows = [json.loads(line) for line in out.read_text().splitlines()]
        print(table([r for r in rows if r["revolutions"] == a.revolutions
                     and r["friction"] == a.friction], a.table))
        return 0
    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["config"], r["omega"], r["revolutions"], r["friction"],
                      "kick_low" in r or "kick_high" in r))
    tasks = [(a.case, name, w, a.revolutions, a.friction, a.kick, sets, a.settled_only)
             for name in (a.only or CONFIGS) for w in a.speeds
             if (name, w, a.revolutions, a.friction, a.kick) not in done]
    print(f"{len(tasks)} runs to make", file=sys.stderr)
    with ProcessPoolExecutor(a.jobs) as pool:
        futures = [pool.submit(one, t) for t in tasks]
        for fut in as_completed(futures):
            row = fut.result()
            with out.open("a") as f:
                f.write(json.dumps(row) + "\n")
            print(json.dumps(row), file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
