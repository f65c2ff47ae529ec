"""ROM (three contact treatments) against the full-order beam reference, paper N=22, k=4.

Writes docs/contact-reference.png and prints the JSON of docs/contact.md's table.
Run: .venv/bin/python docs/scripts/contact_reference.py [revolutions]
"""

import dataclasses
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from contact.sweep import derive_step, run_speed  # noqa: E402
from modalrub.schema import load_case  # noqa: E402
from modalrub.stages import modes, rom, simulate  # noqa: E402
from rom import full_interface, read_interface, read_modes  # noqa: E402

REVS = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
SPEEDS = (300.0, 343.0)

case = load_case(ROOT / "cases" / "paper-n22-k4")
if not (case.out / "rom.npz").exists():
    modes.run(case)
    rom.run(case)
face = read_interface(case.out / "rom.npz")
full = full_interface(*(read_modes(p) for p in modes.outputs(case)))
base = dataclasses.replace(simulate.settings(case), revolutions=REVS)
rows, runs = [], {}
for speed in SPEEDS:
    h = derive_step(face, base, speed, reference_face=full.interface)  # one step for all
    ref = run_speed(full.interface, dataclasses.replace(base, method="lagrange",
                                                        model="beam-full"),
                    speed, step=h, pulse=full.pulse, to_pair=full.to_pair, rom_face=face)
    runs[(speed, "full")] = ref
    for method in ("lagrange", "lcp", "penalty"):
        r = run_speed(face, dataclasses.replace(base, method=method), speed, step=h)
        runs[(speed, method)] = r
        n = min(r.time.size, ref.time.size)
        err = np.sqrt(((r.q[:n] - ref.q[:n]) ** 2).mean(0)) / np.sqrt((ref.q[:n] ** 2).mean(0))
        dt = r.time[1] - r.time[0]
        rows.append({"omega": speed, "method": method, "motion": r.motion,
                     "reference_motion": ref.motion,
                     "q_rms_error": [round(float(e), 3) for e in err],
                     "max_casing_mm": round(1e3 * r.stats["max_amplitude_casing"], 3),
                     "reference_max_casing_mm": round(1e3 * ref.stats["max_amplitude_casing"], 3),
                     "max_disk_mm": round(1e3 * r.stats["max_amplitude_disk"], 4),
                     "reference_max_disk_mm": round(1e3 * ref.stats["max_amplitude_disk"], 4),
                     "impulse_Ns": round(float(r.normal_force[:n].sum() * dt), 3),
                     "reference_impulse_Ns": round(float(ref.normal_force[:n].sum() * dt), 3),
                     "contact_fraction": round(r.stats["contact_fraction"], 4),
                     "reference_contact_fraction": round(ref.stats["contact_fraction"], 4),
                     "max_penetration_mm": round(1e3 * r.stats["max_penetration"], 4)})
for row in rows:
    print(json.dumps(row))

fig, axes = plt.subplots(3, len(SPEEDS), figsize=(12, 8), sharex="col")
colors = {"full": "k", "lagrange": "tab:red", "lcp": "tab:blue", "penalty": "tab:green"}
for c, speed in enumerate(SPEEDS):
    for key, color in colors.items():
        r = runs[(speed, key)]
        lw = 1.6 if key == "full" else 0.8
        axes[0, c].plot(r.time, 1e3 * r.q[:, 0], color=color, lw=lw, label=key)
        axes[1, c].plot(r.time, 1e3 * r.q[:, 2], color=color, lw=lw)
        axes[2, c].plot(r.time, r.normal_force.sum(1) / 1e3, color=color, lw=lw)
    axes[0, c].set_title(f"Omega = {speed:g} rad/s")
    axes[0, c].set_ylabel("q_c1 (1e-3)")
    axes[1, c].set_ylabel("q_b1 (1e-3)")
    axes[2, c].set_ylabel("total contact force (kN)")
    axes[2, c].set_xlabel("time (s)")
axes[0, 0].legend(loc="upper right", fontsize=8)
fig.suptitle("ROM (lagrange, lcp, penalty) vs full-order beam reference, N = 22, k = 4, "
             f"mu = {base.friction:g}, {REVS:g} revolutions")
fig.tight_layout()
fig.savefig(ROOT / "docs" / "contact-reference.png", dpi=110)
