"""Where each method fails: the stability and accuracy atlas of the contact treatments.

For each contact treatment (``lagrange``, ``lcp``, ``penalty``) and basis (the paper's
``pair``, the ``default`` Craig-Bampton basis of the case, the ``full`` order: every beam
mode) the outcome of a run of cases/paper-n22-k4 (N = 22, k = 4) at a damped speed (310
rad/s) and at an interacting one (335 rad/s, where the full order rubs) over the time step
h / h_crit (h_crit = 2 / omega_max of what is integrated, contact.plan.stability_limit;
steps above it are run, not refused), the friction coefficient and, for the penalty law, its
stiffness. Every run lasts 50 revolutions from the case's derived pulse. Outcomes:

- ``stable_accurate``: the motion class equals the reference's and the contact fraction is
  within ``CONTACT_TOLERANCE`` of it;
- ``stable_wrong``: finite and not divergent where the reference is not, but another class or
  contact fraction;
- ``blown_up``: non-finite, or divergent where the reference is not;
- ``solver_failed``: the contact solver hit its iteration cap or met a singular system in at
  least one step (contact.kernel's ``solver_failures``), whatever the motion.

The reference at each speed and friction is the full order with exact multipliers
(``lagrange``) at h = 0.25 h_crit, half the step the case derives; the same run at the derived
step (0.5 h_crit) is in the grid, and the ``reference`` rows say whether the two agree.

    .venv/bin/python bench/atlas.py --json [--quick] [--jobs 2] [--out docs/data/atlas.jsonl]
        [--plot docs/atlas]

``--json`` prints one JSON object per line: ``"kind": "point"`` rows (``method``, ``basis``,
``modes``, ``speed``, ``speed_role``, ``h_ratio``, ``step``, ``steps_per_passage``, ``mu``,
``penalty_stiffness``, ``outcome``, ``motion``, ``status``, ``contact_fraction``,
``tail_amplitude``, ``max_penetration``, ``solver_failures``, ``reference_motion``,
``reference_contact_fraction``, ``cpu_seconds``), ``"kind": "reference"`` rows and one
``"kind": "summary"`` row (points, wall seconds, outcome counts). With ``--out FILE`` each run
is also appended to FILE.partial as it ends, a rerun skips the points found there, and FILE
is written (the partial removed) once every point is done. ``--plot PREFIX`` draws
PREFIX-interacting.png, PREFIX-damped.png and PREFIX-penalty.png from the rows.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from contact.plan import METHODS  # noqa: E402

CASE = ROOT / "cases" / "paper-n22-k4"
SPEEDS = {"damped": 310.0, "interacting": 335.0}  # rad/s; the full order's verdicts there
REVOLUTIONS = 50.0
BASES = ("pair", "default", "full")
FRICTIONS = (0.0, 0.1, 0.5, 1.0, 2.0)
# h / h_crit; "derived" is the step the case derives for the basis (for the pair far below
# 0.05: its accuracy bound, 100 steps per blade passage, not its stability limit, sets it).
# The full order's smallest ratios would cost minutes a run: 0.25 is its reference's.
H_RATIOS = {"pair": ("derived", 0.01, 0.05, 0.1, 0.25, 0.5, 0.9, 1.2),
            "default": (0.05, 0.1, 0.25, 0.5, 0.9, 1.2),
            "full": (0.25, 0.5, 0.9, 1.2)}
STIFFNESSES = (1e6, 1e7, 1e8, 1e9, 1e10)  # N/m, the penalty law's
REFERENCE = {"basis": "full", "method": "lagrange", "h_ratio": 0.25}
# a contact fraction within this of the reference's is accurate: the reference's own change
# between h = 0.5 and 0.25 h_crit is reported in its rows (reference_spread)
CONTACT_TOLERANCE = 0.1
OUTCOMES = ("stable_accurate", "stable_wrong", "blown_up", "solver_failed")


def grid(quick: bool) -> list[dict]:
    """Every point: basis, method, speed role, h_ratio, mu, penalty stiffness."""
    points = []

    def add(basis, method, role, h, mu, kp=1e8):
        points.append({"basis": basis, "method": method, "speed_role": role, "h_ratio": h,
                       "mu": mu, "penalty_stiffness": kp if method == "penalty" else None})

    if quick:
        for role in SPEEDS:
            for mu in (0.1, 1.0, 2.0):
                add("full", "lagrange", role, 0.25, mu)
                for method in METHODS:
                    for h in ("derived", 1.2):
                        add("pair", method, role, h, mu)
                    for h in (0.5, 1.2):
                        add("default", method, role, h, mu)
            for kp in (1e6, 1e10):
                add("default", "penalty", role, 0.5, 0.1, kp)
        return points
    for role in SPEEDS:
        for basis in BASES:
            for method in METHODS:
                for mu in FRICTIONS:
                    for h in H_RATIOS[basis]:
                        add(basis, method, role, h, mu)
        # the penalty law's stiffness: against the step on the two reduced bases, at the
        # nominal step on the full order
        for mu in (0.1, 1.0):
            for basis in ("pair", "default"):
                for kp in STIFFNESSES:
                    for h in (0.1, 0.5, 0.9):
                        if kp != 1e8:
                            add(basis, "penalty", role, h, mu, kp)
        for kp in STIFFNESSES:
            if kp != 1e8:
                add("full", "penalty", role, 0.5, 0.1, kp)
    return points


def _key(p: dict) -> tuple:
    return (p["basis"], p["method"], p["speed_role"], str(p["h_ratio"]), p["mu"],
            p["penalty_stiffness"])


_FACES = {}


def _faces():
    """The three modal interfaces (built once per process from the case's files)."""
    if not _FACES:
        from modalrub.loading import load_case
        from modalrub.stages import modes
        from rom import build_interface, full_interface, read_interface, read_modes

        case = load_case(CASE)
        dm = [read_modes(p) for p in modes.outputs(case)]
        _FACES.update(pair=build_interface(*dm, basis="pair"),
                      default=read_interface(case.out / "rom.npz"), full=full_interface(*dm))
    return _FACES


def run_point(point: dict) -> dict:
    """One run of the grid, integrated and classified as a sweep's speed is
    (contact.sweep.run_speed), at the point's step even above the stability limit."""
    from contact.plan import stability_limit, time_step
    from contact.sweep import run_speed
    from modalrub.loading import load_case
    from modalrub.stages.simulate import settings as case_settings

    face = _faces()[point["basis"]]
    speed = SPEEDS[point["speed_role"]]
    kp = point["penalty_stiffness"] or 1e8
    s = dataclasses.replace(case_settings(load_case(CASE)), method=point["method"],
                            friction=point["mu"], penalty_stiffness=kp,
                            revolutions=REVOLUTIONS, max_extension=1.0)  # a fixed length
    limit = stability_limit(face, method=s.method, penalty_stiffness=kp)
    h = time_step(face, s, speed) if point["h_ratio"] == "derived" else \
        point["h_ratio"] * limit
    t0 = time.process_time()
    run = run_speed(face, s, speed, step=h, allow_unstable=True)
    cpu = time.process_time() - t0
    st = run.stats
    passage = 2 * math.pi / (face.n_blades * speed)
    return {**point, "kind": "point", "modes": face.n_modes, "speed": speed,
            "h_ratio_value": h / limit, "step": h, "stability_limit": limit,
            "steps_per_passage": passage / h, "motion": run.motion, "status": run.status,
            "contact_fraction": st["contact_fraction"], "tail_amplitude": st["tail_amplitude"],
            "max_penetration": st["max_penetration"],
            "solver_failures": int(st["solver_failures"]),
            "first_solver_failure": st["first_solver_failure"],
            "steps": int(st["steps"]), "cpu_seconds": cpu}


def outcome(row: dict, ref: dict) -> str:
    """The row's outcome against the reference row of its speed and friction."""
    if row["status"] == "nonfinite":
        return "blown_up"
    if row["solver_failures"] > 0:
        return "solver_failed"
    if row["motion"] == "divergent" and ref["motion"] != "divergent":
        return "blown_up"
    if row["motion"] == ref["motion"] and \
            abs(row["contact_fraction"] - ref["contact_fraction"]) <= CONTACT_TOLERANCE:
        return "stable_accurate"
    return "stable_wrong"


def finish(rows: list[dict]) -> list[dict]:
    """Outcomes of the point rows, and the reference rows."""
    refs, nominal = {}, {}
    for r in rows:
        if r["basis"] == REFERENCE["basis"] and r["method"] == REFERENCE["method"]:
            if r["h_ratio"] == REFERENCE["h_ratio"]:
                refs[(r["speed_role"], r["mu"])] = r
            elif r["h_ratio"] == 0.5:
                nominal[(r["speed_role"], r["mu"])] = r
    out = []
    for r in rows:
        ref = refs.get((r["speed_role"], r["mu"]))
        if ref is None:
            continue  # no reference at this friction (the penalty stiffness rows at mu = 1
            # on the full order are not in the grid)
        out.append({**r, "outcome": outcome(r, ref), "reference_motion": ref["motion"],
                    "reference_contact_fraction": ref["contact_fraction"]})
    for (role, mu), ref in sorted(refs.items()):
        nom = nominal.get((role, mu))
        out.append({"kind": "reference", "speed_role": role, "speed": ref["speed"], "mu": mu,
                    "basis": ref["basis"], "method": ref["method"],
                    "h_ratio": ref["h_ratio"], "motion": ref["motion"],
                    "contact_fraction": ref["contact_fraction"],
                    "tail_amplitude": ref["tail_amplitude"],
                    "at_derived_step": None if nom is None else
                    {"motion": nom["motion"], "contact_fraction": nom["contact_fraction"]},
                    "reference_spread": None if nom is None else
                    abs(nom["contact_fraction"] - ref["contact_fraction"]),
                    "converged_verdict": None if nom is None else
                    nom["motion"] == ref["motion"]})
    return out


def _cost(p: dict) -> float:
    """A rough relative cost, to start the longest runs first."""
    modes = {"pair": 4, "default": 201, "full": 817}[p["basis"]]
    h = 0.004 if p["h_ratio"] == "derived" else p["h_ratio"]
    return modes / max(h, 1e-3) * (2 if p["speed_role"] == "interacting" else 1)


def run_all(points: list[dict], *, jobs: int, partial: Path | None) -> list[dict]:
    done = {}
    if partial is not None and partial.exists():
        for line in partial.read_text().splitlines():
            with contextlib.suppress(json.JSONDecodeError, KeyError):
                r = json.loads(line)
                done[_key(r)] = r
    todo = sorted((p for p in points if _key(p) not in done), key=_cost, reverse=True)
    print(f"atlas: {len(points)} points, {len(points) - len(todo)} already done, "
          f"{len(todo)} to run with {jobs} worker(s)", file=sys.stderr)
    sink = partial.open("a") if partial is not None else None
    try:
        def keep(r):
            done[_key(r)] = r
            if sink is not None:
                sink.write(json.dumps(r) + "\n")
                sink.flush()
            print(f"  [{len(done)}/{len(points)}] {r['basis']:7s} {r['method']:8s} "
                  f"{r['speed_role']:11s} h/hc {r['h_ratio_value']:.3g} mu {r['mu']:g} "
                  f"kp {r['penalty_stiffness'] or 0:.0e}: {r['motion']} ({r['status']}, "
                  f"contact {r['contact_fraction']:.2f}, failures {r['solver_failures']}) "
                  f"{r['cpu_seconds']:.1f} s", file=sys.stderr, flush=True)

        if jobs <= 1:
            for p in todo:
                keep(run_point(p))
        else:
            ctx = multiprocessing.get_context("forkserver")
            with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
                for fut in as_completed([pool.submit(run_point, p) for p in todo]):
                    keep(fut.result())
    finally:
        if sink is not None:
            sink.close()
    return [done[_key(p)] for p in points]


_COLORS = {"stable_accurate": "#2ca02c", "stable_wrong": "#e6b800", "blown_up": "#d62728",
           "solver_failed": "#7b3fa0"}
_LETTERS = {"damped": "d", "sustained": "S", "divergent": "D", "permanent_contact": "P"}
_LABELS = {"stable_accurate": "stable, accurate", "stable_wrong": "stable, wrong",
           "blown_up": "blown up", "solver_failed": "solver failed"}


def plot(rows: list[dict], prefix: str) -> list[Path]:
    """The maps: per speed, a panel per basis and method (h / h_crit against mu), and the
    penalty law's stiffness against the step."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    pts = [r for r in rows if r["kind"] == "point"]
    refs = {(r["speed_role"], r["mu"]): r for r in rows if r["kind"] == "reference"}
    written = []
    legend = [Patch(color=_COLORS[o], label=_LABELS[o]) for o in OUTCOMES]
    legend.append(Patch(color="w", label="letters: the run's motion (d damped, S sustained, "
                        "D divergent)"))
    for role, speed in SPEEDS.items():
        fig, axes = plt.subplots(3, 3, figsize=(13, 10), sharex=True, sharey=True)
        for i, basis in enumerate(BASES):
            for j, method in enumerate(METHODS):
                ax = axes[i, j]
                sel = [r for r in pts if r["speed_role"] == role and r["basis"] == basis
                       and r["method"] == method and (r["penalty_stiffness"] in (None, 1e8))]
                for r in sel:  # friction on an even scale: 0 and 0.1 apart
                    xy = (r["h_ratio_value"], FRICTIONS.index(r["mu"]))
                    ax.scatter(*xy, s=190, marker="s", color=_COLORS[r["outcome"]],
                               edgecolor="k", linewidth=0.4)
                    ax.annotate(_LETTERS[r["motion"]], xy, ha="center", va="center",
                                fontsize=7, color="w" if r["outcome"] != "stable_wrong"
                                else "k")
                modes = sel[0]["modes"] if sel else "?"
                law = " (k_p = 1e8 N/m)" if method == "penalty" else ""
                ax.set_title(f"{basis} ({modes} modes), {method}{law}", fontsize=10)
                ax.axvline(1.0, color="0.4", ls=":", lw=1)
                ax.set_xscale("log")
                ax.set_yticks(range(len(FRICTIONS)), [f"{mu:g}" for mu in FRICTIONS])
                ax.set_ylim(-0.6, len(FRICTIONS) - 0.4)
                if i == 2:
                    ax.set_xlabel("h / h_crit")
                if j == 0:
                    ax.set_ylabel("friction coefficient mu")
        ref_text = ", ".join(f"mu {mu:g} {r['motion']} ({100 * r['contact_fraction']:.0f}%)"
                             for (rr, mu), r in sorted(refs.items()) if rr == role)
        fig.suptitle(f"N = 22, k = 4 at {speed:g} rad/s ({role}), 50 revolutions\n"
                     f"reference (full order, lagrange, h = 0.25 h_crit; contact in % of the "
                     f"steps): {ref_text}", fontsize=10)
        fig.legend(handles=legend, loc="lower center", ncol=5, frameon=False)
        fig.tight_layout(rect=(0, 0.04, 1, 0.95))
        path = Path(f"{prefix}-{role}.png")
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    steps = (0.1, 0.5, 0.9)
    panels = [(role, mu) for mu in (0.1, 1.0) for role in SPEEDS]
    fig, axes = plt.subplots(2, 4, figsize=(14, 7), sharex=True, sharey=True)
    for i, basis in enumerate(("pair", "default")):
        for j, (role, mu) in enumerate(panels):
            ax = axes[i, j]
            for r in pts:
                if r["method"] == "penalty" and r["basis"] == basis and r["mu"] == mu \
                        and r["speed_role"] == role and r["h_ratio"] in steps:
                    xy = (steps.index(r["h_ratio"]), STIFFNESSES.index(r["penalty_stiffness"]))
                    ax.scatter(*xy, s=260, marker="s", color=_COLORS[r["outcome"]],
                               edgecolor="k", linewidth=0.4)
                    ax.annotate(_LETTERS[r["motion"]], xy, ha="center", va="center",
                                fontsize=8, color="w" if r["outcome"] != "stable_wrong"
                                else "k")
            ax.set_title(f"{basis}, {SPEEDS[role]:g} rad/s ({role}), mu = {mu:g}", fontsize=10)
            ax.set_xticks(range(len(steps)), [f"{h:g}" for h in steps])
            ax.set_yticks(range(len(STIFFNESSES)), [f"{k:.0e}" for k in STIFFNESSES])
            ax.set_xlim(-0.6, len(steps) - 0.4)
            ax.set_ylim(-0.6, len(STIFFNESSES) - 0.4)
            if i == 1:
                ax.set_xlabel("h / h_crit (h_crit includes k_p)")
            if j == 0:
                ax.set_ylabel("penalty stiffness k_p (N/m)")
    fig.suptitle("The penalty law: stiffness against the step (N = 22, k = 4, 50 revolutions)",
                 fontsize=11)
    fig.legend(handles=legend, loc="lower center", ncol=5, frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    path = Path(f"{prefix}-penalty.png")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    written.append(path)
    return written


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print the rows as JSON lines")
    p.add_argument("--quick", action="store_true", help="a small subset (a few minutes)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes")
    p.add_argument("--out", type=Path, help="write the rows to this file (JSON lines)")
    p.add_argument("--plot", metavar="PREFIX", help="draw PREFIX-{interacting,damped,"
                   "penalty}.png")
    p.add_argument("--from", dest="source", type=Path,
                   help="plot / print the rows of this file instead of running")
    a = p.parse_args(argv)
    if a.jobs < 1:
        p.error("--jobs must be >= 1")
    t0 = time.perf_counter()
    if a.source is not None:
        rows = [json.loads(line) for line in a.source.read_text().splitlines() if line]
    else:
        from modalrub import driver
        from modalrub.loading import load_case

        with contextlib.redirect_stdout(sys.stderr):  # stdout is for the JSON lines
            if driver.run_case(load_case(CASE), until="rom", progress=False) != 0:
                raise SystemExit(f"{CASE}: could not build the modal interface")
        points = grid(a.quick)
        partial = None if a.out is None else a.out.with_name(a.out.name + ".partial")
        rows = finish(run_all(points, jobs=a.jobs, partial=partial))
        counts = {o: sum(r.get("outcome") == o for r in rows) for o in OUTCOMES}
        rows.append({"kind": "summary", "quick": a.quick, "points": len(points),
                     "rows": sum(r["kind"] == "point" for r in rows),
                     "wall_seconds": time.perf_counter() - t0, "jobs": a.jobs,
                     "cpu_seconds": sum(r.get("cpu_seconds", 0.0) for r in rows),
                     "outcomes": counts, "revolutions": REVOLUTIONS,
                     "contact_tolerance": CONTACT_TOLERANCE})
        if a.out is not None:
            tmp = a.out.with_name(a.out.name + ".tmp")
            tmp.write_text("".join(json.dumps(r) + "\n" for r in rows))
            os.replace(tmp, a.out)
            partial.unlink(missing_ok=True)
    if a.json:
        for r in rows:
            print(json.dumps(r))
    if a.plot:
        for path in plot(rows, a.plot):
            print(f"wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
