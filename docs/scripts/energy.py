"""Why it rubs: where the energy goes in a sustained and a divergent full-order run.

The full-order reference (every beam mode, exact multipliers) of cases/paper-n22-k4 at a
sustained and at a divergent speed of its mu = 0.1 sweep (docs/data/basis-n22-k4-mu0.1.json),
with the kernel's energy audit (contact.kernel.integrate: scheme energy, damping loss, work
of the normal contact forces, of friction and of the pulse) and each mode's energy at 1 kHz,
grouped by structure and nodal diameter. Writes docs/contact-energy.png and
docs/data/energy.json.

    .venv/bin/python docs/scripts/energy.py [--revolutions 50]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from contact.integrator import simulate  # noqa: E402
from contact.kernel import ENERGY_NAMES  # noqa: E402
from contact.plan import make_plan, pulse_amplitude, time_step  # noqa: E402
from modalrub import driver  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.stages import modes  # noqa: E402
from modalrub.stages.simulate import settings as case_settings  # noqa: E402
from rom import full_interface, read_modes  # noqa: E402

SPEEDS = {"sustained": 330.0, "divergent": 345.0}  # rad/s, the reference's verdicts


def run(face, settings, speed, revolutions):
    s = dataclasses.replace(settings, method="lagrange", revolutions=revolutions)
    h = time_step(face, s, speed)
    return simulate(face, make_plan(
        face, speed=speed, clearance=s.clearance, friction=s.friction, method=s.method,
        step=h, duration=revolutions * 2 * math.pi / speed, output_rate=1000.0,
        pulse_amplitude=pulse_amplitude(face, s), pulse_duration=s.pulse_duration,
        divergence_amplitude=s.divergence_amplitude, mode_energy=True))


def by_family(face, mode_energy):
    """{("casing" | "disk", nd): energy (n,)}, the modes grouped by their labels."""
    labels = [("casing", lab) for lab in face.casing.labels] + \
        [("disk", lab) for lab in face.disk.labels]
    out = {}
    for i, (struct, lab) in enumerate(labels):
        key = (struct, int(lab.split()[1]))
        out[key] = out.get(key, 0.0) + mode_energy[:, i]
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--revolutions", type=float, default=50.0)
    a = p.parse_args(argv)
    case = load_case(ROOT / "cases" / "paper-n22-k4")
    if driver.run_case(case, until="modes", progress=False) != 0:
        raise SystemExit("the modes stage failed")
    face = full_interface(*(read_modes(q) for q in modes.outputs(case)))
    settings = case_settings(case)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex="col")
    summary = {}
    for col, (verdict, speed) in enumerate(SPEEDS.items()):
        r = run(face, settings, speed, a.revolutions)
        fam = by_family(face, r.mode_energy)
        total = sum(fam.values())
        tail = r.time >= r.time[-1] - 0.3 * (r.time[-1] - r.time[0])
        share = {f"{s} nd {p}": float(e[tail].mean() / total[tail].mean())
                 for (s, p), e in fam.items()}
        top = sorted(share, key=share.get, reverse=True)[:6]
        ax = axes[0, col]
        for name in top:
            s, _, p = name.split()
            ax.semilogy(r.time, fam[(s, int(p))], lw=0.8,
                        label=f"{s}, {p} nodal diameters ({100 * share[name]:.0f}%)")
        ax.set_title(f"{verdict} at {speed:g} rad/s (full order, mu = {settings.friction:g})")
        ax.set_ylabel("modal energy (J)")
        ax.set_ylim(bottom=max(1e-6, float(total.max()) * 1e-8))
        ax.legend(fontsize=7, loc="lower right")
        e = dict(zip(ENERGY_NAMES, r.energy.T, strict=True))
        ax = axes[1, col]
        ax.plot(r.time, e["normal_work"], label="normal contact work")
        ax.plot(r.time, e["friction_work"], label="friction work")
        ax.plot(r.time, -e["damping_loss"], label="damping (loss)")
        ax.plot(r.time, e["pulse_work"], label="pulse", ls=":")
        ax.plot(r.time, e["energy_casing"] + e["energy_disk"], color="k", lw=1.2,
                label="energy of the structures")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("cumulative work (J)")
        ax.legend(fontsize=7, loc="upper left")
        balance = (e["energy_casing"] + e["energy_disk"] - e["energy_casing"][0]
                   - e["energy_disk"][0] - (e["pulse_work"] + e["normal_work"]
                                            + e["friction_work"] - e["damping_loss"]))
        summary[verdict] = {
            "omega": speed, "status": r.status, "duration": float(r.time[-1]),
            "shares_of_tail_energy": {k: share[k] for k in top},
            "work": {k: float(v[-1]) for k, v in e.items()},
            "balance_residual_relative": float(np.abs(balance).max()
                                               / np.abs(e["energy_casing"]
                                                        + e["energy_disk"]).max())}
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "contact-energy.png", dpi=100)
    (ROOT / "docs" / "data" / "energy.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
