"""What rubs in the default case: its tail energy by nodal diameter and the frequencies of the
groups that carry it.

Reads the default case's sweep (cases/paper-n22-k4/out, as docs/scripts/paper_sweeps.py or
`modalrub run` leaves it), draws docs/report-energy.png (the report's figure) and, for each
interacting speed, integrates the same run again (the full order with the sweep's settings,
for the revolutions the sweep's run lasted) with the four recorded coordinates pointed at the
lowest family of the four groups that hold most of the tail's energy, to give each group's
dominant frequency over the tail (the casing's in the fixed frame, the disk's in its rotating
frame) against the group's natural frequency and the rotation frequency, and the speed at
which its wave travels in the fixed frame (the casing's h-diameter wave at 2 pi f / h; the
disk's p-diameter counter-rotating wave at Omega - 2 pi f / p). Writes
docs/data/what-rubs.json.

    .venv/bin/python docs/scripts/what_rubs.py
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import post  # noqa: E402
from contact import read_sweep  # noqa: E402
from contact.energy import PARTS, mode_groups  # noqa: E402
from contact.integrator import simulate  # noqa: E402
from contact.plan import plan_run  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.stages import modes  # noqa: E402
from modalrub.stages.simulate import reference_settings  # noqa: E402
from rom import full_interface, read_modes  # noqa: E402
from rom.coincidence import in_range  # noqa: E402


def dominant(x: np.ndarray, dt: float) -> float:
    """Hz, the frequency of the largest peak of a windowed signal's spectrum."""
    x = x - x.mean()
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    return float(np.fft.rfftfreq(x.size, dt)[int(np.argmax(spectrum))])


def main() -> int:
    case = load_case(ROOT / "cases" / "paper-n22-k4")
    sweep = read_sweep(case.out)
    found = in_range(sweep.info["group_frequencies"], int(sweep.info["n_blades"]),
                     sweep.omega.tolist())
    post.plot_energy_by_diameter(sweep, coincidences=found).savefig(
        ROOT / "docs" / "report-energy.png", dpi=100)
    face = full_interface(*(read_modes(p) for p in modes.outputs(case)))
    groups = mode_groups(face)
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    out = []
    for row in sweep.rows():
        if row.motion == "damped" or row.tail_energy_nd is None:
            continue
        table = np.array(row.tail_energy_nd)
        lead = np.argsort(-table, axis=None, kind="stable")[:4]
        picks = []  # (part, nd, a mode of its lowest family)
        for p, nd in zip(*np.unravel_index(lead, table.shape), strict=True):
            sel = np.flatnonzero((groups.part == p) & (groups.nd == nd) & (groups.family == 1))
            picks.append((int(p), int(nd), sel[:1]))
        rows = np.zeros((4, face.n_modes))
        col = 0
        for _, _, sel in picks:
            for m in sel:
                rows[col, m] = 1.0
                col += 1
        probe = dataclasses.replace(face, to_pair=rows)
        settings = dataclasses.replace(reference_settings(case), revolutions=row.revolutions,
                                       max_extension=1.0)
        run = simulate(probe, plan_run(probe, settings, row.omega))
        tail = run.time >= run.time[-1] - 0.3 * (run.time[-1] - run.time[0])
        dt = float(run.time[1] - run.time[0])
        rotation = row.omega / (2 * math.pi)
        entry = {"omega": row.omega, "motion": row.motion, "rotation_hz": rotation,
                 "energy_pattern": row.energy_pattern, "family_pattern": row.family_pattern,
                 "gap_pattern": row.gap_pattern, "rerun_motion_status": run.status,
                 "groups": []}
        col = 0
        for p, nd, sel in picks:
            f = dominant(run.q[tail, col], dt)
            speed = math.nan if nd == 0 else 2 * math.pi * f / nd if PARTS[p] == "casing" \
                else row.omega - 2 * math.pi * f / nd
            entry["groups"].append({
                "part": PARTS[p], "nd": nd, "share": float(table[p, nd] / table.sum()),
                "natural_hz": float(omega[sel[0]] / (2 * math.pi)), "dominant_hz": f,
                "engine_orders": f / rotation, "wave_speed": speed})
            col += len(sel)
        out.append(entry)
        print(f"{row.omega:g} rad/s {row.motion}: " + "; ".join(
            f"{g['part']} ND {g['nd']} ({100 * g['share']:.0f}%) at {g['dominant_hz']:.1f} Hz "
            f"(natural {g['natural_hz']:.1f}, {g['engine_orders']:.2f} EO), wave at "
            f"{g['wave_speed']:.1f} rad/s"
            for g in entry["groups"]))
    data = {"case": "paper-n22-k4", "coincidences": [dataclasses.asdict(c) for c in found],
            "speeds": out}
    (ROOT / "docs" / "data" / "what-rubs.json").write_text(json.dumps(data, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
