"""The 2D twin in the validation set: its default basis against a richer one (docs/contact.md 2.7).

cases/paper-n22-k4-fem run through the driver in two scratch copies, 13 speeds from 0.85 to
1.15 Omega_ct (speed_unit = "critical"), 50 revolutions, mu = 0.1, the derived pulse: with its
own basis (Craig-Bampton, the blade-tip constraint modes and the casing's modes to 4e5 rad/s)
and with a richer one (fixed-interface modes to 3e4 rad/s, the casing's modes to 1e6 rad/s).
Writes docs/data/validation-twin.json (per basis: modes, step, classes, wall seconds) and prints
the table.

    .venv/bin/python docs/scripts/validation_twin.py --work /tmp/twin [--jobs 2]

The work directory keeps the two cases' out/ folders: a rerun recomputes only what is stale.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from modalrub import driver  # noqa: E402
from modalrub.loading import load_case  # noqa: E402

TWIN = ROOT / "cases" / "paper-n22-k4-fem" / "case.toml"
OUT = ROOT / "docs" / "data" / "validation-twin.json"
STUDY = """[study]
speed_unit = "critical"
speed_start = 0.85
speed_stop = 1.15
speed_count = 13
"""
RICHER = ('basis = "craig-bampton"\nfixed_interface_frequency = 30000.0\n'
          'casing_max_frequency = 1000000.0')
ABBREV = {"damped": "d", "sustained": "S", "divergent": "D", "permanent_contact": "P"}


def case_text(basis: str) -> str:
    """The twin's case.toml with the validation sweep, 50 revolutions and ``basis``
    ("default" or "richer")."""
    text = TWIN.read_text()
    text = text[:text.index("[study]")] + STUDY
    text = text.replace("[contact]", "[time]\nrevolutions = 50.0\n\n[contact]", 1)
    if basis == "richer":
        if 'basis = "craig-bampton"' not in text:
            raise SystemExit(f"{TWIN}: expected its [rom] basis = \"craig-bampton\"")
        text = text.replace('basis = "craig-bampton"', RICHER, 1)
    return text


def main(argv=None) -> int:
    from contact import read_sweep

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--work", required=True, help="directory of the two scratch cases")
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args(argv)
    out = {}
    for basis in ("default", "richer"):
        d = Path(a.work) / basis
        d.mkdir(parents=True, exist_ok=True)
        text = case_text(basis)
        if not (d / "case.toml").is_file() or (d / "case.toml").read_text() != text:
            (d / "case.toml").write_text(text)
        case = load_case(d)
        t0 = time.perf_counter()
        if driver.run_case(case, until="simulate", jobs=a.jobs, progress=False) != 0:
            raise SystemExit(f"{d}: the run failed")
        sweep = read_sweep(case.out)
        out[basis] = {"modes": sweep.info["modes"], "step": sweep.info["steps"][0],
                      "omega": sweep.omega.tolist(), "motion": list(sweep.motion),
                      "confidence": list(sweep.confidence),
                      "wall_seconds": time.perf_counter() - t0}
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    speeds = out["default"]["omega"]
    print("| Omega (rad/s) | " + " | ".join(f"{w:.1f}" for w in speeds) + " |")
    print("|---|" + "---|" * len(speeds))
    for basis, r in out.items():
        print(f"| {basis} ({r['modes']} modes) | " +
              " | ".join(ABBREV[m] for m in r["motion"]) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
