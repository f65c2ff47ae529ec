"""Convergence in the time step with impacts, and the energy balance of a long rub.

On cases/paper-n22-k4 (N = 22, k = 4, clearance and mu from the case) at an interacting speed,
335 rad/s (the full-order reference rubs there, docs/contact.md 2.3):

1. For each basis (the pair, the case's default basis from out/rom.npz, the full order) and
   each contact treatment (lagrange, lcp, penalty at the case's stiffness): the run from rest
   with the case's derived pulse (it drives the casing past the clearance within the first
   millisecond) over a short horizon, at h0, h0/2, h0/4, h0/8, h0/16, against a reference at
   h0/64 (h0/32 for the full order). h0 is the derived step (contact.plan.time_step)
   rounded down to a whole fraction of the pulse duration, so that the pulse lasts the same
   time at every step (with the raw step it lasts round(tau/h) steps and its impulse jumps by
   up to 2% between step sizes, an erratic O(h) error of its own; --derived-step keeps it).
   Outputs every h0, so that every step size has them at the same times. Error: the largest
   |q - q_ref| of the pair coordinates (Run.q) over the outputs up to a horizon, relative to
   the largest |q_ref| there; likewise the casing's radial amplitude history. The errors are
   taken over nested horizons (2, 1, 0.5, 0.25, 0.1, 0.05 revolutions: prefixes of the same
   runs); the order is fitted (least squares of log error against log h) over the longest
   horizon whose errors decrease monotonically with h to below RESOLVED at h0/16 (the
   shortest if none does), and is also given over the whole run.
   The same again with the pulse's impulse as an initial velocity instead of the pulse: the
   scheme samples the force of the step that ends the pulse as zero, where the exact hat
   average is half of it, an O(h) error (h / (2 tau) of the response) that the contact runs
   with the pulse carry whatever the contact law; with the impulse the impacts are the only
   non-smooth events.
   Control, no contact (clearance 1 m), on the pair and the default basis, with either
   excitation, against the closed-form damped oscillators (first order with the pulse,
   second with the impulse). Not on the full order: there the step is set by the stability
   of modes three orders of magnitude above the pair's, so the pair coordinates'
   discretisation error at h0 is already near the round-off floor of the recurrence (its
   coefficient 2/h^2 - omega^2 keeps omega^2 to eps / (omega h)^2: a phase error
   eps t / (omega h^2) that grows as h falls; it shows on the default basis at h0/16).
2. The energy audit (contact.kernel.ENERGY_NAMES) of a 100-revolution run, default basis and
   full order, lagrange: the largest |E_casing + E_disk + damping loss - normal work - friction
   work - pulse work - (its value at t = 0)| relative to the largest term and to the normal
   work (the rotor's), the final terms and the contact fraction.

--json prints one JSON object per line (kind "convergence" or "energy"), --out writes the
same lines to a file, --plot draws the errors against h (one panel per basis); progress goes
to stderr. --quick: the pair and the default basis, h0 .. h0/4 against h0/32, and the default
basis's energy run (under 3 minutes).

    .venv/bin/python bench/convergence.py --json [--quick] [--out docs/data/atlas-convergence.jsonl]
        [--plot docs/atlas-convergence.png] [--revolutions 2] [--derived-step]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from contact.integrator import simulate  # noqa: E402
from contact.kernel import ENERGY_NAMES  # noqa: E402
from contact.plan import METHODS, RunSettings, make_plan, pulse_amplitude, time_step  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from rom import build_interface, full_interface, read_interface, read_modes  # noqa: E402

CASE = ROOT / "cases" / "paper-n22-k4"
SPEED = 335.0  # rad/s: the full-order reference's sustained rub (docs/contact.md 2.3)
BASES = ("pair", "craig-bampton", "full")  # the paper's, the case's default, the full order
HORIZONS = (2.0, 1.0, 0.5, 0.25, 0.1, 0.05)  # revolutions (fractions of --revolutions)
RESOLVED = 0.1  # a horizon's finest-step error must be below this to fit an order over it
FREE_CLEARANCE = 1.0  # m: no blade reaches the casing
ENERGY_REVOLUTIONS = 100.0


def log(*args) -> None:
    print(*args, file=sys.stderr, flush=True)


def faces(case, names) -> dict:
    """{basis: ModalInterface}: the case's interface brought up to date by the driver (as
    `modalrub run CASE --until rom` would), the pair and the full order from its modes files."""
    from modalrub import driver
    from modalrub.stages import modes

    with contextlib.redirect_stdout(sys.stderr):  # stdout is for the JSON lines
        code = driver.run_case(case, until="rom", progress=False)
    if code != 0:
        raise SystemExit(f"{case.directory}: could not build the modal interface")
    dm = [read_modes(p) for p in modes.outputs(case)]
    make = {"pair": lambda: build_interface(*dm, basis="pair"),
            "craig-bampton": lambda: read_interface(case.out / "rom.npz"),
            "full": lambda: full_interface(*dm)}
    out = {name: make[name]() for name in names}
    if "craig-bampton" in out and out["craig-bampton"].basis != "craig-bampton":
        log(f"note: the case's basis is {out['craig-bampton'].basis!r}, not craig-bampton")
    return out


def base_step(face, settings: RunSettings, *, aligned: bool) -> tuple[float, float]:
    """(h0, the derived step): h0 is the derived step, rounded down to tau / n for a whole n
    (tau the pulse duration) when ``aligned``."""
    derived = time_step(face, settings, SPEED)
    if not aligned:
        return derived, derived
    tau = settings.pulse_duration
    return tau / math.ceil(tau / derived - 1e-9), derived


def integrate(face, settings: RunSettings, *, step: float, duration: float, interval: float,
              clearance: float, impulse: bool = False, energy: bool = False):
    """One run from rest at SPEED; ``impulse``: the pulse's impulse as an initial velocity
    instead of the pulse. Returns (Run, CPU seconds)."""
    force = pulse_amplitude(face, settings)
    extra = {}
    if impulse:
        extra["initial_velocity"] = np.asarray(face.pulse, float) * force * \
            settings.pulse_duration
        force = 0.0
    t0 = time.process_time()
    plan = make_plan(face, speed=SPEED, clearance=clearance, friction=settings.friction,
                     method=settings.method, step=step, duration=duration,
                     output_rate=1.0 / interval, pulse_amplitude=force,
                     pulse_duration=settings.pulse_duration,
                     divergence_amplitude=settings.divergence_amplitude,
                     penalty_stiffness=settings.penalty_stiffness, energy=energy, **extra)
    run = simulate(face, plan)
    return run, time.process_time() - t0


def closed_form(face, settings: RunSettings, times: np.ndarray, *, impulse: bool):
    """(q (n, 4), casing amplitude (n,)) of the free structures (no contact) from rest under
    the pulse (or with its impulse as the initial velocity): each mode a damped oscillator."""
    c, d = face.casing, face.disk
    omega = np.concatenate([c.omega, d.omega])
    xi = np.concatenate([c.damping, d.damping])
    force = pulse_amplitude(face, settings) * np.asarray(face.pulse, float)
    tau = settings.pulse_duration
    wd = omega * np.sqrt(1.0 - xi**2)
    sigma = xi * omega

    def free(q0, v0, s):  # (n, m): free response after s of the state (q0, v0)
        e = np.exp(-sigma * s)
        return e * (q0 * np.cos(wd * s) + (v0 + sigma * q0) / wd * np.sin(wd * s))

    qs, amps = [], []
    for chunk in np.array_split(times, max(1, times.size // 2000)):
        t = chunk[:, None]
        if impulse:
            q = free(0.0, force * tau, t)
        else:
            static = force / omega**2

            def during(s, static=static):
                e = np.exp(-sigma * s)
                return (static * (1 - e * (np.cos(wd * s) + sigma / wd * np.sin(wd * s))),
                        static * e * omega**2 / wd * np.sin(wd * s))

            qt, vt = during(np.array(tau))
            q = np.where(t < tau, during(np.minimum(t, tau))[0], free(qt, vt, t - tau))
        qs.append(q @ face.to_pair.T)
        amps.append(np.abs(q[:, :c.n_modes] @ c.radial.T).max(axis=1))
    return np.concatenate(qs), np.concatenate(amps)


def fit_order(steps, errors) -> float:
    """The slope of log error against log h (least squares); NaN with a zero error."""
    e = np.asarray(errors, float)
    if (e <= 0).any() or e.size < 2:
        return math.nan
    return float(np.polyfit(np.log(steps), np.log(e), 1)[0])


def relative_errors(runs, ref_q, ref_amp, mask) -> tuple[list, list]:
    scale_q = np.abs(ref_q[mask]).max()
    scale_a = np.abs(ref_amp[mask]).max()
    errs = [float(np.abs(q[mask] - ref_q[mask]).max() / scale_q) for q, _ in runs]
    amps = [float(np.abs(a[mask] - ref_amp[mask]).max() / scale_a) for _, a in runs]
    return errs, amps


def series(basis, face, settings: RunSettings, *, contact: bool, levels: int, ref_level: int,
           revolutions: float, aligned: bool, impulse: bool = False) -> dict:
    """One convergence series: the runs at h0 / 2^j, j < levels, against the run at
    h0 / 2^ref_level (contact) or the closed form (no contact)."""
    h0, derived = base_step(face, settings, aligned=aligned)
    n0 = int(math.ceil(revolutions * 2 * math.pi / SPEED / h0 - 1e-9))
    duration = n0 * h0  # a multiple of every h0 / 2^j: the last output coincides too
    clearance = settings.clearance if contact else FREE_CLEARANCE
    cpu = 0.0
    runs, stats = [], []
    steps = [h0 / 2**j for j in range(levels)]
    times = None
    for h in steps:
        run, sec = integrate(face, settings, step=h, duration=duration, interval=h0,
                             clearance=clearance, impulse=impulse)
        cpu += sec
        if run.status != "completed":
            log(f"  {basis} {settings.method}: h = {h:.4g} s {run.status}")
        if times is None:
            times = run.time
        elif run.time.shape != times.shape or np.abs(run.time - times).max() > 1e-3 * h0:
            raise SystemExit(f"{basis} {settings.method}: output times differ at h = {h:.4g}")
        runs.append((run.q, run.amplitude[:, 0]))
        stats.append(run.stats)
        log(f"  {basis:13s} {settings.method:8s} {'contact' if contact else 'free':7s} "
            f"h = {h:.4g} s: {int(run.stats['steps'])} steps, "
            f"{int(run.stats['contact_steps'])} with contact, {sec:.1f} s")
    if contact:
        ref_step = h0 / 2**ref_level
        ref, sec = integrate(face, settings, step=ref_step, duration=duration, interval=h0,
                             clearance=clearance, impulse=impulse)
        cpu += sec
        log(f"  {basis:13s} {settings.method:8s} reference h = {ref_step:.4g} s: "
            f"{int(ref.stats['steps'])} steps, {int(ref.stats['contact_steps'])} with "
            f"contact, {sec:.1f} s")
        if ref.time.shape != times.shape or np.abs(ref.time - times).max() > 1e-3 * h0:
            raise SystemExit(f"{basis} {settings.method}: the reference's output times differ")
        ref_q, ref_amp = ref.q, ref.amplitude[:, 0]
        touching = ref.normal_force.sum(axis=1) > 0
        ref_info = {"reference": f"h0/{2**ref_level}", "reference_step": ref_step,
                    "reference_contact_steps": int(ref.stats["contact_steps"]),
                    "reference_status": ref.status}
    else:
        ref_q, ref_amp = closed_form(face, settings, times, impulse=impulse)
        touching = np.zeros(times.size, bool)
        ref_info = {"reference": "closed form", "reference_step": None}
    revolution = 2 * math.pi / SPEED
    by_horizon = {}
    for frac in HORIZONS:
        rev = revolutions * frac / HORIZONS[0]
        mask = times <= rev * revolution * (1 + 1e-9)
        errs, amps = relative_errors(runs, ref_q, ref_amp, mask)
        falling = all(b < a for a, b in zip(errs, errs[1:], strict=False))
        by_horizon[rev] = {"errors": errs, "amplitude_errors": amps,
                           "order": fit_order(steps, errs), "monotone": bool(falling),
                           "contact_fraction_of_reference": float(touching[mask].mean())}
    # the longest horizon over which the errors fall monotonically and the finest step is
    # within RESOLVED of the reference (an O(1) error is a lost trajectory, not an order);
    # else the shortest
    chosen = next((r for r, v in by_horizon.items()
                   if v["monotone"] and v["errors"][-1] < RESOLVED), min(by_horizon))
    best, whole = by_horizon[chosen], by_horizon[revolutions]
    # the recurrence's round-off floor over the chosen horizon (module docstring), an upper
    # estimate: eps/2 t / (omega h^2) for the slowest pair mode and the finest step compared
    finest = ref_step if contact else steps[-1]
    floor = 0.5 * np.finfo(float).eps * chosen * revolution / (
        float(np.min(face.pair_omega)) * finest**2)
    first = times[touching][0] if touching.any() else None
    return {"kind": "convergence", "basis": basis, "modes": face.n_modes,
            "method": settings.method, "contact": contact,
            "excitation": "impulse" if impulse else "pulse", "speed": SPEED,
            "horizon_revolutions": chosen, "steps": steps, "errors": best["errors"],
            "amplitude_errors": best["amplitude_errors"], "order": best["order"],
            "amplitude_order": fit_order(steps, best["amplitude_errors"]),
            "monotone": best["monotone"],
            "successive_orders": [float(math.log2(a / b)) if a > 0 and b > 0 else math.nan
                                  for a, b in zip(best["errors"], best["errors"][1:],
                                                  strict=False)],
            "contact_fraction_of_reference": best["contact_fraction_of_reference"],
            **ref_info, "contact_steps": [int(s["contact_steps"]) for s in stats],
            "run_steps": [int(s["steps"]) for s in stats],
            "first_contact_time": None if first is None else float(first),
            "run_revolutions": revolutions, "order_whole_run": whole["order"],
            "errors_whole_run": whole["errors"],
            "by_horizon": {f"{r:g}": v for r, v in by_horizon.items()},
            "roundoff_floor_estimate": floor,
            "derived_step": derived, "h0": h0, "output_interval": h0,
            "pulse_aligned": aligned, "cpu_seconds": cpu}


def energy_run(basis, face, settings: RunSettings, *, revolutions: float) -> dict:
    """The energy audit of one long run at SPEED with the derived step."""
    s = dataclasses.replace(settings, method="lagrange")
    h = time_step(face, s, SPEED)
    run, cpu = integrate(face, s, step=h, duration=revolutions * 2 * math.pi / SPEED,
                         interval=1.0 / s.output_rate, clearance=s.clearance, energy=True)
    e = dict(zip(ENERGY_NAMES, run.energy.T, strict=True))
    balance = (e["energy_casing"] + e["energy_disk"] + e["damping_loss"] - e["normal_work"]
               - e["friction_work"] - e["pulse_work"])
    residual = np.abs(balance - balance[0]).max()
    largest = max(np.abs(v).max() for v in e.values())
    st = run.stats
    log(f"  {basis:13s} energy, {revolutions:g} revolutions: {int(st['steps'])} steps, "
        f"{run.status}, residual {residual:.3g} J, {cpu:.1f} s")
    return {"kind": "energy", "basis": basis, "modes": face.n_modes, "method": s.method,
            "speed": SPEED, "revolutions": revolutions, "step": h, "status": run.status,
            "duration": float(run.time[-1]),
            "residual_relative": float(residual / largest),
            "residual_over_rotor_work": float(residual / np.abs(e["normal_work"]).max()),
            "residual_joules": float(residual), "initial_energy": float(balance[0]),
            "final": {k: float(v[-1]) for k, v in e.items()},
            "contact_fraction": float(st["contact_steps"] / max(st["steps"], 1.0)),
            "cpu_seconds": cpu}


def plot(lines, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    conv = [r for r in lines if r["kind"] == "convergence"]
    bases = [b for b in BASES if any(r["basis"] == b for r in conv)]
    kinds = [x for x in ("pulse", "impulse") if any(r["excitation"] == x for r in conv)]
    colours = {"lagrange": "tab:blue", "lcp": "tab:orange", "penalty": "tab:green"}
    titles = {"pulse": "the case's pulse (100 us)", "impulse": "its impulse as initial velocity"}
    fig, axes = plt.subplots(len(kinds), len(bases), figsize=(5.6 * len(bases),
                                                              5.2 * len(kinds)),
                             squeeze=False)
    for i, kind in enumerate(kinds):
        for ax, basis in zip(axes[i], bases, strict=True):
            rows = [r for r in conv if r["basis"] == basis and r["excitation"] == kind]
            for r in rows:
                h = np.array(r["steps"]) * 1e6
                if r["contact"]:
                    style = dict(color=colours[r["method"]], ls="-", marker="o", ms=5)
                    label = f"{r['method']}: order {r['order']:.2f}"
                else:
                    style = dict(color="k", ls="--", marker="s", ms=4)
                    label = f"no contact: order {r['order']:.2f}"
                if r["horizon_revolutions"] != r["run_revolutions"]:
                    label += f" (first {r['horizon_revolutions']:g} rev)"
                ax.loglog(h, r["errors"], label=label, **style)
            _guides(ax, rows)
            ax.set_xlabel("time step h (us)")
            ax.set_ylabel("max |q - q_ref| / max |q_ref|")
            ax.set_title(f"{basis} ({rows[0]['modes']} modes); {titles[kind]}", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2,
                      frameon=False)
    fig.suptitle(f"cases/paper-n22-k4 at {SPEED:g} rad/s: error of the pair coordinates "
                 f"against h over {conv[0]['run_revolutions']:g} revolutions from rest\n"
                 "(or over the first part, in brackets, where the errors fall monotonically "
                 f"to below {RESOLVED:g}); reference h0/64 (full order h0/32), no contact "
                 "against the closed form; grey triangles: slopes 1 and 2", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _guides(ax, rows) -> None:
    """Slope-1 and slope-2 triangles (a factor 2 in h) above the data at the left, and the
    step sizes as the h ticks."""
    h = np.unique(np.concatenate([np.array(r["steps"]) * 1e6 for r in rows]))
    e = np.concatenate([np.array(r["errors"]) for r in rows])
    e = e[e > 0]
    top = e.max() * 4
    for slope, x0 in ((1, h.min() * 1.1), (2, h.min() * 2.9)):
        x1 = 2 * x0
        y0 = top / 2**slope
        ax.plot([x0, x1, x1, x0], [y0, y0, top, y0], color="0.35", lw=0.9)
        ax.text(x1 * 1.04, math.sqrt(y0 * top), str(slope), fontsize=8, color="0.25",
                va="center")
    ax.set_ylim(e.min() / 3, top * 2)
    ax.set_xticks(h, [f"{x:.3g}" for x in h])
    ax.minorticks_off()


def table(lines) -> str:
    out = []
    for r in lines:
        if r["kind"] == "convergence":
            what = f"{'contact' if r['contact'] else 'free'} ({r['excitation']})"
            errs = " ".join(f"{e:.2e}" for e in r["errors"])
            out.append(f"{r['basis']:13s} {r['modes']:4d} {r['method']:8s} {what:16s} "
                       f"order {r['order']:5.2f} over {r['horizon_revolutions']:g} rev "
                       f"(whole run {r['order_whole_run']:5.2f}); errors {errs}; contact "
                       f"steps {r['contact_steps']}; {r['cpu_seconds']:.0f} s")
        else:
            out.append(f"{r['basis']:13s} {r['modes']:4d} energy over {r['revolutions']:g} rev:"
                       f" residual {r['residual_relative']:.2e} of the largest term, "
                       f"{r['residual_over_rotor_work']:.2e} of the normal work; contact "
                       f"fraction {r['contact_fraction']:.2f}; final "
                       + ", ".join(f"{k} {v:.4g} J" for k, v in r["final"].items()))
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print JSON lines only")
    p.add_argument("--quick", action="store_true",
                   help="pair and default basis, h0 .. h0/4 against h0/32 (< 3 minutes)")
    p.add_argument("--out", type=Path, help="write the JSON lines to this file")
    p.add_argument("--plot", type=Path, help="draw the errors against h (PNG)")
    p.add_argument("--revolutions", type=float, default=2.0,
                   help="horizon of the convergence runs (revolutions)")
    p.add_argument("--derived-step", action="store_true",
                   help="h0 = the derived step as is (the pulse then lasts round(tau/h) steps)")
    args = p.parse_args(argv)
    case = load_case(CASE)
    from modalrub.stages.simulate import settings as case_settings

    base = case_settings(case)
    names = BASES[:2] if args.quick else BASES
    face = faces(case, names)
    levels = 3 if args.quick else 5
    wall0 = time.perf_counter()
    # compile / load the cached kernel outside the timings
    integrate(face[names[0]], base, step=1e-6, duration=1e-5, interval=1e-6,
              clearance=base.clearance)
    lines = []
    for basis in names:
        ref_level = 5 if args.quick or basis == "full" else 6
        for impulse in (False, True):
            common = dict(levels=levels, ref_level=ref_level, revolutions=args.revolutions,
                          aligned=not args.derived_step, impulse=impulse)
            for method in METHODS:
                s = dataclasses.replace(base, method=method)
                lines.append(series(basis, face[basis], s, contact=True, **common))
            if basis != "full":  # the control (module docstring: not on the full order)
                s = dataclasses.replace(base, method="lagrange")
                lines.append(series(basis, face[basis], s, contact=False, **common))
    for basis in names[1:]:  # the default basis and the full order
        lines.append(energy_run(basis, face[basis], base, revolutions=ENERGY_REVOLUTIONS))
    log(f"wall {time.perf_counter() - wall0:.0f} s")
    text = "\n".join(json.dumps(line) for line in lines) + "\n"
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    if args.plot:
        plot(lines, args.plot)
    if args.json:
        print(text, end="")
    else:
        print(table(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
