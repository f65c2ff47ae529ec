"""Size of the modal basis: truncated eigenbases of the beam model against the reference.

N = 22, k = 4, mu = 0.1, 20 revolutions, the speeds of the full-order sweep; bases made of
every beam mode below a cut-off frequency (`rom.full_interface(max_frequency=...)`), contact
by exact multipliers of the basis (`lagrange` with the basis' own flexibility). Reads the
reference and the 4-mode ROM from contact_sweeps.py's results; writes
docs/contact-basis.png and prints the motion table.
Run: .venv/bin/python docs/scripts/contact_basis.py [DATA]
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

from contact import read_sweep  # noqa: E402
from contact.sweep import derive_step, run_speed  # noqa: E402
from modalrub.schema import load_case  # noqa: E402
from modalrub.stages import modes, simulate  # noqa: E402
from rom import full_interface, read_interface, read_modes  # noqa: E402

DATA = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/contact-docs") / "paper-n22-k4"
CUTS = (3e3, 1e4, 5e4, 2e5)  # rad/s
MOTION_Y = {"damped": 0, "sustained": 1, "permanent_contact": 2, "divergent": 3}
COLORS = {"damped": "tab:green", "sustained": "tab:orange", "permanent_contact": "tab:purple",
          "divergent": "tab:red"}


def merged(labels):
    out = {}
    for label in labels:
        sw = read_sweep(DATA / label)
        out.update(zip(map(float, sw.omega), sw.motion, strict=True))
    return out


case = load_case(ROOT / "cases" / "paper-n22-k4")
face = read_interface(case.out / "rom.npz")
reference = merged(("full", "full-fine"))
speeds = sorted(reference)
rows = {"ROM, 4 modes (lcp)": merged(("lcp-full-grid", "lcp-full-fine-grid"))}
settings = dataclasses.replace(simulate.settings(case), revolutions=20.0, method="lagrange",
                               model="beam-full")
sizes = {}
for cut in CUTS:
    basis = full_interface(*(read_modes(p) for p in modes.outputs(case)), max_frequency=cut)
    m = basis.interface.casing.n_modes + basis.interface.disk.n_modes
    label = f"{m} modes (< {cut:g} rad/s)"
    sizes[label] = m
    rows[label] = {}
    for w in speeds:
        h = derive_step(basis.interface, settings, w)
        r = run_speed(basis.interface, settings, w, step=h, pulse=basis.pulse,
                      to_pair=basis.to_pair, rom_face=face)
        rows[label][w] = r.motion
rows["full order, 817 modes"] = reference

fig, ax = plt.subplots(figsize=(12, 3.6))
for y, (label, motions) in enumerate(rows.items()):
    for w in speeds:
        ax.plot(w, y, "s", ms=11, color=COLORS[motions[w]])
    agree = sum(motions[w] == reference[w] for w in speeds)
    rows[label]["agreement"] = f"{agree}/{len(speeds)}"
ax.set_yticks(range(len(rows)), [f"{k}  [{v['agreement']}]" for k, v in rows.items()])
crit = None
disk, casing = (read_modes(p) for p in modes.outputs(case))
crit = (casing.frequency(4) + disk.frequency(4)) / 4
ax.axvline(crit, color="k", lw=0.8, ls=":")
for m, c in COLORS.items():
    ax.plot([], [], "s", color=c, label=m)
ax.legend(fontsize=8, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.18))
ax.set_xlabel("Omega (rad/s)")
ax.set_xlim(speeds[0] - 5, speeds[-1] + 5)
ax.set_title("N = 22, k = 4, mu = 0.1, 20 revolutions: motion by basis size "
             "[speeds agreeing with the full order]; dotted: Omega_ct", fontsize=10)
fig.tight_layout()
fig.savefig(ROOT / "docs" / "contact-basis.png", dpi=100)
print(json.dumps({k: {str(w): v for w, v in r.items()} for k, r in rows.items()}, indent=1))
print(np.array(speeds).tolist())
