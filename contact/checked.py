"""A sweep on a cheap basis whose verdicts are checked against a reference, a-posteriori.

:func:`checked_sweep` runs every speed on the cheap interface, then the reference on a sample
of the speeds (:func:`check_sample`: every speed the cheap basis calls interacting, its
neighbours on either side, and every ``stride``-th of the others, the ends included: half of a
cheap basis's misses are damped calls inside the reference's band, so the sample cannot be the
flagged speeds alone). Where the two disagree on damped against interacting at more than
``tolerance`` of the checked speeds, it escalates: the reference runs every speed and gives
every verdict. Otherwise the reference's verdict stands where it ran and the cheap one
elsewhere. The result records, per speed, which model gave the verdict and which checked it
(``SweepResult.info["verdicts"]``).

:func:`direct_sweep` is the other route: the reference at every speed, for when the check would
cost about as much as the reference itself; its record has the same form.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from contact.plan import RunSettings
from contact.results import SweepResult, simulation_filename, write_sweep
from contact.sweep import run_sweep
from rom.files import atomic_path
from rom.interface import ModalInterface

__all__ = ["check_sample", "checked_sweep", "direct_sweep"]


def check_sample(motions, stride: int = 4) -> list[int]:
    """The indices (in sweep order, speeds ascending) the reference checks (module
    docstring)."""
    n = len(motions)
    picked = set()
    for i, m in enumerate(motions):
        if m != "damped":
            picked.update(j for j in (i - 1, i, i + 1) if 0 <= j < n)
    others = [i for i in range(n) if i not in picked]
    picked.update(others[::stride])
    if others:
        picked.add(others[-1])
    return sorted(picked)


def checked_sweep(cheap: ModalInterface, reference: ModalInterface, settings: RunSettings,
                  reference_settings: RunSettings, speeds, *, directory: str | Path,
                  names: tuple[str, str], tolerance: int = 0, stride: int = 4,
                  jobs: int = 1, progress: bool = False, engine=None, note: dict | None = None,
                  **extra) -> SweepResult:
    """The sweep of ``speeds`` (ascending) on ``cheap``, checked against ``reference``
    (module docstring); ``names`` (cheap, reference) label the models in the record,
    ``tolerance`` is the number of disagreements allowed before escalating, ``note`` more
    entries for the record. Files as :func:`contact.sweep.run_sweep` writes them, in
    ``directory``."""
    directory = Path(directory)
    speeds = [float(w) for w in speeds]
    if speeds != sorted(speeds):
        raise ValueError("checked_sweep: the speeds must be ascending (neighbours are checked)")
    first = run_sweep(cheap, settings, speeds, directory=directory, jobs=jobs,
                      progress=progress, engine=engine, **extra)
    sample = check_sample(first.motion, stride)
    scratch = directory / "reference"
    # interrupted or failed, the scratch stays: the reference's finished runs are kept for
    # the next run (run_sweep's resume); removed once the sweep is complete
    checked = run_sweep(reference, reference_settings, [speeds[i] for i in sample],
                        directory=scratch, jobs=jobs, progress=progress, engine=engine,
                        **extra)
    agree = {i: (first.motion[i] == "damped") == (checked.motion[j] == "damped")
             for j, i in enumerate(sample)}
    disagreed = sum(not a for a in agree.values())
    escalated = disagreed > tolerance
    # the reference's row and file of each speed it ran: the checked ones, and the others
    # when escalated
    by_ref = {i: (row, scratch / simulation_filename(j))
              for j, (i, row) in enumerate(zip(sample, checked.rows(), strict=True))}
    rest = [i for i in range(len(speeds)) if i not in by_ref] if escalated else []
    if rest:
        more = run_sweep(reference, reference_settings, [speeds[i] for i in rest],
                         directory=scratch / "rest", jobs=jobs, progress=progress,
                         engine=engine, **extra)
        by_ref.update({i: (row, scratch / "rest" / simulation_filename(j))
                       for j, (i, row) in enumerate(zip(rest, more.rows(), strict=True))})
    rows, per_speed = [], []
    cheap_rows = first.rows()
    for i, w in enumerate(speeds):
        if i in agree:
            row, source = by_ref[i]
            entry = {"omega": w, "model": names[1], "checked_by": names[1],
                     names[0]: first.motion[i], "agree": agree[i]}
        elif escalated:
            row, source = by_ref[i]
            entry = {"omega": w, "model": names[1], "checked_by": None,
                     names[0]: first.motion[i], "agree": None}
        else:
            row, source = cheap_rows[i], None
            entry = {"omega": w, "model": names[0], "checked_by": None, "agree": None}
        if source is not None:
            with atomic_path(directory / simulation_filename(i)) as tmp:
                shutil.copyfile(source, tmp)
        rows.append(row)
        per_speed.append(entry)
    shutil.rmtree(scratch, ignore_errors=True)
    info = dict(first.info)
    info["steps"] = [r.step for r in rows]
    info["verdicts"] = {"route": "checked", "cheap": names[0], "reference": names[1],
                        "checked": len(sample), "disagreed": disagreed,
                        "tolerance": tolerance, "escalated": escalated, **(note or {}),
                        "per_speed": per_speed}
    sweep = SweepResult.from_rows(directory, rows, first.files, info)
    write_sweep(directory / "sweep.npz", sweep)
    return sweep


def direct_sweep(reference: ModalInterface, settings: RunSettings, speeds, *,
                 directory: str | Path, names: tuple[str, str], note: dict | None = None,
                 **extra) -> SweepResult:
    """The sweep of ``speeds`` on ``reference`` alone, recorded as :func:`checked_sweep`
    records its verdicts (every one the reference's, none checked): the route for when the
    check would cost about as much as the reference. ``extra`` goes to
    :func:`contact.sweep.run_sweep`."""
    sweep = run_sweep(reference, settings, [float(w) for w in speeds], directory=directory,
                      **extra)
    sweep.info["verdicts"] = {
        "route": "direct", "cheap": names[0], "reference": names[1], "checked": 0,
        "disagreed": 0, "tolerance": None, "escalated": False, **(note or {}),
        "per_speed": [{"omega": float(w), "model": names[1], "checked_by": None,
                       "agree": None} for w in sweep.omega]}
    write_sweep(Path(directory) / "sweep.npz", sweep)
    return sweep
