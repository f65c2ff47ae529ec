"""Compute the sweeps shown in docs/contact.md (results under DATA, read by contact_plots.py).

For each paper case: the ROM sweep with the default method (lcp) and with the paper's
physical correction (lagrange), over the case's speeds; for N = 22, k = 4 also the
full-order beam reference over a coarser grid (and at two speeds for N = 24, k = 3), and
the ROM at mu = 0.5 and 1.
Run: .venv/bin/python docs/scripts/contact_sweeps.py [rom|full|full24|full-fine] [DATA]
"""

import dataclasses
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from contact.sweep import derive_step, run_sweep  # noqa: E402
from modalrub.schema import load_case  # noqa: E402
from modalrub.stages import modes, rom, simulate  # noqa: E402
from rom import full_interface, read_interface, read_modes  # noqa: E402

CASES = ("paper-n22-k2", "paper-n22-k3", "paper-n22-k4", "paper-n22-k5", "paper-n24-k3")
WHAT = sys.argv[1] if len(sys.argv) > 1 else "rom"
DATA = Path(sys.argv[2] if len(sys.argv) > 2 else "/tmp/contact-docs")
REVS_FULL = 20.0  # revolutions of the full-order sweep (1 to 5 s per revolution)


def prepared(name):
    case = load_case(ROOT / "cases" / name)
    if not (case.out / "rom.npz").exists():
        modes.run(case)
        rom.run(case)
    return case, read_interface(case.out / "rom.npz")


if WHAT == "rom":
    for name in CASES:
        case, face = prepared(name)
        for method in ("lcp", "lagrange"):
            s = dataclasses.replace(simulate.settings(case), method=method)
            run_sweep(face, s, case.speeds(), directory=DATA / name / method, jobs=2,
                      progress=True)
        if name == "paper-n22-k4":
            for mu in (0.5, 1.0):
                for method in ("lcp", "lagrange"):
                    s = dataclasses.replace(simulate.settings(case), method=method,
                                            friction=mu)
                    run_sweep(face, s, case.speeds(), directory=DATA / name /
                              f"{method}-mu{mu:g}", jobs=2, progress=True)
elif WHAT in ("full", "full24", "full-fine"):
    name, speeds = {"full": ("paper-n22-k4", [300.0 + 12.5 * i for i in range(9)]),
                    "full24": ("paper-n24-k3", [275.0, 295.0]),
                    "full-fine": ("paper-n22-k4", [315.0, 320.0, 330.0, 335.0, 340.0,
                                                   345.0])}[WHAT]
    case, face = prepared(name)
    full = full_interface(*(read_modes(p) for p in modes.outputs(case)))
    s = dataclasses.replace(simulate.settings(case), method="lagrange", model="beam-full",
                            revolutions=REVS_FULL)
    h = min(derive_step(face, s, w, reference_face=full.interface) for w in speeds)
    tag = "full-fine" if WHAT == "full-fine" else "full"
    run_sweep(full.interface, s, speeds, directory=DATA / name / tag, jobs=2,
              progress=True, pulse=full.pulse, to_pair=full.to_pair, rom_face=face, step=h)
    # the ROM with the same step and duration, for the comparison
    for method in ("lcp", "lagrange"):
        run_sweep(face, dataclasses.replace(s, method=method, model="beam"), speeds,
                  directory=DATA / name / f"{method}-{tag}-grid", jobs=1, step=h)
