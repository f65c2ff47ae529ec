"""The ``study`` stage: the speed sweep at every combination of a grid of other case keys.

A case with a ``[study.grid]`` (or ``modalrub run --set KEY=V1,V2,...``) is a map: each
combination of the grid's values is the case with those keys set (``grids.grid_points``,
checked like a case file), and its speeds are swept as the simulate stage would. Each run is
an ordinary run whose result is cached by content under ``out/points/``:

- ``out/points/structure-<hash>/``: a combination's modes and modal interface (``modes/``,
  ``rom.npz``, the layout of a case's ``out/``) and ``point.json`` (the stages' summary
  fragments); the hash covers the sections those stages read (model, disk, casing, beam, fem,
  rom) and the source digest of their code, so combinations that differ only in contact,
  excitation or time keys share one;
- ``out/points/run-<hash>/``: one speed of one combination, ``speed.npz`` (the simulate
  stage's format) and ``point.json`` (its row); the hash covers the structure's hash, every
  run setting (``simulate.settings``: contact, excitation, time, the divergence threshold,
  the model type), the speed in rad/s and the source digest of the simulate stage's code.

A point is written into ``out/points/.partial-...`` and renamed when complete, so a point
directory that exists is finished; rerunning, extending or interrupting a study recomputes
only what is missing, and a changed key or changed code never reuses a result.

With ``study.adaptive = true`` the case's speeds are a coarse grid, refined per combination
where the motion changes between neighbours: every interval whose ends differ in motion is
bisected until it is at most ``study.refine_tolerance`` wide (:func:`next_speeds`); the
equivalent full grid is the coarse grid refined everywhere to the finest level
(:func:`equivalent_count`). Bisection submits a midpoint as soon as both ends are known, so
the workers stay busy; the points computed do not depend on the order results arrive in.

The runs go to an engine (``contact.engine``): a Dask scheduler (``--scheduler ADDRESS``) or,
without one, a Dask LocalCluster of ``--jobs`` workers. Results come back to this process,
which writes them; a tqdm bar counts the runs on stderr when interactive.

The stage writes ``out/map.json`` and ``out/map.csv`` and returns the summary's ``"map"``
rows (the varied keys by their dotted names, ``omega`` in rad/s, the motion, ...) and
``"study"`` (what was computed against the equivalent full grid).
"""

from __future__ import annotations

import csv
import dataclasses
import inspect
import io
import json
import math
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from contact.engine import EngineError
from contact.limits import LIMIT_FIELDS, field_unit
from modalrub.checks import check_map_size, check_run_size
from modalrub.errors import CaseError
from modalrub.grids import check_map, grid_points
from modalrub.schema import SECTIONS, Case, format_value, format_values
from modalrub.stages import Stage, mesh, modes, rom, simulate
from rom import atomic_path
from rom.files import content_digest

__all__ = ["bisect", "equivalent_count", "map_csv", "next_speeds", "study_warnings",
           "run_study", "run_key", "structure_key"]

_STRUCTURE_SECTIONS = ("model", "disk", "casing", "beam", "fem", "rom")
_RPM = 60.0 / (2.0 * math.pi)


# ---------------------------------------------------------------- adaptive refinement


def next_speeds(known: dict[float, str], tolerance: float,
                pending: Iterable[float] = ()) -> list[float]:
    """The midpoints to evaluate next: of every two neighbouring speeds, both known, whose
    motions differ and which are more than ``tolerance`` apart. Neighbours are taken among
    the known and the ``pending`` speeds (submitted, not back yet), so that results may come
    back in any order: an interval with a pending speed inside is not one yet."""
    s = sorted(set(known) | set(pending))
    return [a + (b - a) / 2 for a, b in zip(s, s[1:], strict=False)
            if a in known and b in known and known[a] != known[b]
            and b - a > tolerance * (1 + 1e-9)  # the slack of levels(): no extra level
            and a < a + (b - a) / 2 < b]  # adjacent floats: nothing left to bisect


def levels(width: float, tolerance: float) -> int:
    """Bisections that bring an interval of ``width`` to at most ``tolerance``."""
    return max(0, math.ceil(math.log2(width / tolerance) - 1e-12))


def equivalent_count(coarse: Sequence[float], tolerance: float) -> int:
    """Points of the full grid the bisection is equivalent to: every coarse interval divided
    as finely as the bisection divides its narrowest (``levels`` of its width)."""
    s = sorted(coarse)
    return 1 + sum(2 ** levels(b - a, tolerance) for a, b in zip(s, s[1:], strict=False))


def bisect(coarse: Sequence[float], tolerance: float,
           evaluate: Callable[[list[float]], list[str]]) -> dict[float, str]:
    """{speed: motion}: the coarse grid, then bisection rounds until no interval whose ends
    differ is wider than ``tolerance``; ``evaluate`` gives the motions of a batch."""
    todo = sorted(set(float(w) for w in coarse))
    known: dict[float, str] = {}
    while todo:
        known.update(zip(todo, evaluate(todo), strict=True))
        todo = next_speeds(known, tolerance)
    return known


# ---------------------------------------------------------------- content addresses


def _digest(data) -> str:
    return content_digest(json.dumps(data, sort_keys=True).encode())


def _chain(case: Case) -> list[Stage]:
    """The stages that make a combination's modal interface."""
    return ([mesh.STAGE] if case.model.type == "fem" else []) + [modes.STAGE, rom.STAGE]


def _code(stage: Stage, memo: dict | None) -> str:
    """The source digest the driver uses for a stage's staleness (read once per study)."""
    if memo is None:
        return stage.code_digest()
    if stage.name not in memo:
        memo[stage.name] = stage.code_digest()
    return memo[stage.name]


def _task_code(memo: dict | None) -> str:
    """Digest of this module's task functions, which make what a point stores (the driver's
    digests do not cover this module)."""
    if memo is not None and "tasks" in memo:
        return memo["tasks"]
    text = inspect.getsource(_structure_task) + inspect.getsource(_run_task)
    digest = content_digest(text.encode())
    if memo is not None:
        memo["tasks"] = digest
    return digest


def structure_key(case: Case, memo: dict | None = None) -> str:
    """Content address of a combination's modes and interface: the sections its stages read,
    the source digest the driver uses for their staleness and the task's own code
    (``memo``: digests already read)."""
    # the basis built ("auto": Craig-Bampton in a grid, its route keys unread)
    return _digest({"sections": {n: case.rom.structure() if n == "rom" else
                                 dataclasses.asdict(getattr(case, n))
                                 for n in _STRUCTURE_SECTIONS},
                    "code": [_code(s, memo) for s in _chain(case)] + [_task_code(memo)]})


def run_key(structure: str, settings, speed: float, memo: dict | None = None) -> str:
    """Content address of one run: its structure, its settings, its speed (rad/s, exactly),
    the simulate stage's source digest and the task's own code."""
    return _digest({"structure": structure, "settings": dataclasses.asdict(settings),
                    "speed": float(speed).hex(),
                    "code": [_code(simulate.STAGE, memo), _task_code(memo)]})


# ---------------------------------------------------------------- the tasks (on a worker)


def _structure_task(case: Case) -> tuple[dict[str, bytes], dict, str]:
    """Run a combination's mesh/modes/rom stages in a scratch directory; return their files
    (relative to out/), merged summary fragments and the digest of the code that ran them
    (:func:`_structure_code`)."""
    with tempfile.TemporaryDirectory(prefix="modalrub-structure-") as tmp:
        point = case.replace(path=Path(tmp) / "case.toml")
        fragment = {}
        for stage in _chain(point):
            fragment.update(stage.run(point, jobs=1, progress=False))
        files = {}
        for stage in (modes.STAGE, rom.STAGE):
            for p in stage.outputs(point):
                files[str(p.relative_to(point.out))] = p.read_bytes()
    return files, fragment, _structure_code(case)


_WORKER_CODE: dict = {}


def _structure_code(case: Case, memo: dict | None = None) -> str:
    """The digest of the code a structure task runs with (its stages' and the tasks')."""
    return _digest([_code(s, memo) for s in _chain(case)] + [_task_code(memo)])


def _worker_code() -> str:
    """The digest of the code a task runs with, on the process that runs it: the simulate
    stage's source and this module's tasks (what a run key holds, :func:`run_key`)."""
    if "code" not in _WORKER_CODE:
        _WORKER_CODE["code"] = _digest([simulate.STAGE.code_digest(), _task_code(None)])
    return _WORKER_CODE["code"]


def _run_task(face, settings, speed: float):
    """One run: its row (contact.results.Row), its file (the simulate stage's format) as
    bytes, and the digest of the code that ran it (:func:`_worker_code`)."""
    from contact.sweep import speed_task

    return (*speed_task(face, settings, speed), _worker_code())


# ---------------------------------------------------------------- the cache (this process)


def _points(case: Case) -> Path:
    return case.out / "points"


def _read_point(directory: Path) -> dict | None:
    """A finished point's record, or None (absent or damaged: it is recomputed)."""
    try:
        data = json.loads((directory / "point.json").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) else None


def _cached_row(directory: Path):
    """A finished run point's row (contact.results.Row), or None (absent, incomplete or
    damaged: it is recomputed)."""
    from contact.results import Row

    record = _read_point(directory)
    if record is None or not _verified(directory, record):
        return None
    try:
        return Row.from_dict(record.get("row"), str(directory / "point.json"))
    except ValueError:
        return None


class RunFailed(RuntimeError):
    """A map's run raised: the combination and the speed, then the run's own error."""


def _same_code(engine, theirs: str, ours: str) -> None:
    """Refuse a result computed by other code than this client's (a Dask worker started from
    another checkout): stored under this code's content address, it would poison the
    cache."""
    if theirs != ours:
        raise EngineError(f"{engine.name}: a worker runs other code than this client (its "
                          f"digest {theirs}, this one's {ours}): update its checkout or "
                          "restart it, and run again")


def _row_digest(row) -> str:
    return _digest(row)


def _verified(directory: Path, record: dict) -> bool:
    """Whether a point's files are the ones its record names (each by its digest) and its
    row the one it stored: a truncated, replaced or hand-edited point is not reused."""
    files = record.get("files")
    if not isinstance(files, dict) or not files:
        return False  # recorded before digests were: not verifiable
    if "row" in record and record.get("row_digest") != _row_digest(record["row"]):
        return False
    for name, digest in files.items():
        try:
            if content_digest((directory / name).read_bytes()) != digest:
                return False
        except (OSError, TypeError):
            return False
    return True


def _store(final: Path, files: dict[str, bytes], record: dict) -> None:
    """Write a point into a partial directory and rename it when complete; its record holds
    the digest of each file and of its row (:func:`_verified`)."""
    record = {**record, "files": {name: content_digest(data) for name, data in files.items()}}
    if "row" in record:
        record["row_digest"] = _row_digest(record["row"])
    tmp = final.parent / f".partial-{final.name}-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    for name, data in files.items():
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).write_bytes(data)
    (tmp / "point.json").write_text(json.dumps(record, indent=1))
    if final.exists():  # a damaged one (no readable point.json): replaced
        shutil.rmtree(final)
    os.replace(tmp, final)


class _Combination:
    """One combination of the grid's values: its case, structure and known speeds."""

    def __init__(self, values: dict, case: Case, coarse: tuple[float, ...], memo: dict):
        self.values, self.case, self.coarse = values, case, coarse
        self.structure = structure_key(case, memo)
        self.settings = simulate.settings(case)
        self.scale = None  # rad/s per speed unit, once the structure is known
        self.critical = None
        self.known: dict[float, str] = {}  # speed in study.speed_unit -> motion
        self.rows: dict[float, tuple] = {}  # speed -> (its Row, its point key)
        self.pending: set[float] = set()


def _todo(c: _Combination, case: Case) -> list[float]:
    """The speeds (study.speed_unit) of a combination to look up or run next: the coarse
    grid first, then (adaptive) the midpoints of the intervals to bisect."""
    if not c.known and not c.pending:
        return list(c.coarse)
    if case.study.adaptive:
        return next_speeds(c.known, case.study.refine_tolerance, c.pending)
    return []


def run_study(case: Case, *, engine=None, jobs: int = 1, scheduler: str | None = None,
              progress: bool = False) -> dict:
    """Bring a case's map up to date (module docstring); returns the summary fragment.

    ``engine`` (``contact.engine``) by default: Dask at ``scheduler``, else a LocalCluster
    of ``jobs`` workers.
    """
    from contact.engine import open_engine
    from rom import read_interface

    start = time.perf_counter()
    points = grid_points(case)
    check_map(case, points)
    if not points:
        raise ValueError(f"{case.name}: no study grid ([study.grid] or --set)")
    coarse = tuple(sorted(set(case.speed_values())))
    memo: dict[str, str] = {}  # the stages' source digests, read once
    combos = [_Combination(v, c, coarse, memo) for v, c in points]
    where = _points(case)
    where.mkdir(parents=True, exist_ok=True)
    for tmp in where.glob(".partial-*"):  # an interrupted write: never finished
        shutil.rmtree(tmp, ignore_errors=True)
    counts = {"computed": 0, "cached": 0, "structures_computed": 0}
    own = engine is None
    if own:
        engine = open_engine(scheduler=scheduler, jobs=jobs)
    engine_name = _engine_name(engine, scheduler)
    bar = None
    if progress is True:  # a bar on a terminal (a map's runs are too many for a line each)
        from tqdm import tqdm
        bar = tqdm(total=0, desc="study", unit="run")
    pending: dict = {}  # future -> ("structure", key, case) or ("run", combo, speed, key)
    shared: dict[str, object] = {}  # structure key -> the face as the engine shares it
    faces: dict[str, object] = {}
    critical = case.study.speed_unit == "critical"
    waiting: list[_Combination] = []  # in fractions of Omega_ct: until every one is known
    try:
        def structure_ready(key: str, record: dict) -> None:
            face = read_interface(where / f"structure-{key}" / "rom.npz")
            faces[key], shared[key] = face, None
            for c in combos:
                if c.structure != key:
                    continue
                c.critical = float(record["fragment"]["critical_speed_analytic"])
                # relative speeds as the simulate stage scales them (simulate.speeds)
                c.scale = case.speed_scale(face.critical_speed)
                try:  # absurd runs refused up front, naming the combination
                    simulate.check(c.case, face, c.settings)
                except CaseError as err:
                    raise CaseError(case.path, "study.grid", f"at {format_values(c.values)}: "
                                    f"{err.key}: {err.message}") from None
                if critical:
                    waiting.append(c)
                else:
                    advance(c)
            if critical and len(faces) == len({c.structure for c in combos}):
                # every Omega_ct known: the map in rad/s, bounded as a whole (grids.check_map
                # bounds a map in rad/s before anything runs) before any run is sent
                check_map_size(case.path, case, [check_run_size(
                    case.path, c.case, speeds=[u * c.scale for u in coarse]) for c in combos])
                for c in waiting:
                    advance(c)
                waiting.clear()

        def advance(c: _Combination) -> None:
            """Look up or submit the combination's next speeds (until none is cached)."""
            while True:
                todo = _todo(c, case)
                if not todo:
                    return
                new = False
                for u in todo:
                    w = u * c.scale
                    key = run_key(c.structure, c.settings, w, memo)
                    row = _cached_row(where / f"run-{key}")
                    if row is not None:
                        c.known[u], c.rows[u] = row.motion, (row, key)
                        counts["cached"] += 1
                        new = True
                        continue
                    if shared[c.structure] is None:
                        shared[c.structure] = engine.share(faces[c.structure])
                    fut = engine.submit(_run_task, shared[c.structure], c.settings, w)
                    pending[fut] = ("run", c, u, key)
                    c.pending.add(u)
                    if bar is not None:
                        bar.total += 1
                        bar.refresh()
                if not new:
                    return

        asked = set()
        for c in combos:
            if c.structure in asked:
                continue
            asked.add(c.structure)
            record = _read_point(where / f"structure-{c.structure}")
            finished = record is not None and isinstance(record.get("fragment"), dict) and \
                "critical_speed_analytic" in record["fragment"] and \
                _verified(where / f"structure-{c.structure}", record)
            if finished:
                structure_ready(c.structure, record)
            else:
                pending[engine.submit(_structure_task, c.case)] = ("structure", c.structure,
                                                                   c.case, c)
        while pending:
            for fut in engine.wait_any(pending):
                job = pending[fut]  # left once handled: a run in hand is one still to do
                if job[0] == "structure":
                    try:
                        files, fragment, code = fut.result()
                    except CaseError as err:  # named by the grid's values, not the worker's
                        # copy of the case (a temporary file)
                        at = format_values((k, v) for k, v in job[3].values.items()
                                           if k.partition(".")[0] in _STRUCTURE_SECTIONS)
                        raise CaseError(case.path, "study.grid",
                                        f"at {at}: {err.key}: {err.message}") from None
                    _same_code(engine, code, _structure_code(job[2], memo))
                    record = {"key": job[1], "fragment": fragment}
                    _store(where / f"structure-{job[1]}", files, record)
                    counts["structures_computed"] += 1
                    del pending[fut]
                    structure_ready(job[1], record)
                    continue
                _, c, u, key = job
                try:
                    row, data, code = fut.result()
                except EngineError:  # the engine's (lost workers), not the run's
                    raise
                except Exception as err:  # the run's own failure, named by its combination
                    raise RunFailed(f"the run at {format_values(c.values)}, "
                                    f"{u * c.scale:g} rad/s failed: "
                                    f"{type(err).__name__}: {err}") from err
                _same_code(engine, code, _digest([_code(simulate.STAGE, memo),
                                                  _task_code(memo)]))
                w = u * c.scale
                _store(where / f"run-{key}", {"speed.npz": data},
                       {"key": key, "structure": c.structure, "omega": w,
                        "values": c.values, "settings": dataclasses.asdict(c.settings),
                        "row": row.as_dict()})
                counts["computed"] += 1
                del pending[fut]
                c.pending.discard(u)
                c.known[u], c.rows[u] = row.motion, (row, key)
                if bar is not None:
                    bar.update()
                advance(c)
    except KeyboardInterrupt:  # Ctrl-C: what is stored stays, the next run goes on from it
        from contact.engine import Interrupted

        # the runs known so far: stored (now or before) and still to do
        done = counts["computed"] + counts["cached"]
        raise Interrupted(done, done + len([j for j in pending.values() if j[0] == "run"]),
                          "runs") from None
    finally:
        if bar is not None:
            bar.close()
        if own:
            engine.close()
    from contact.results import Row

    rows = []
    for c in combos:
        for u in sorted(c.known):
            r, point = c.rows[u]
            rows.append({**c.values, "omega": u * c.scale,
                         "omega_ratio": u * c.scale / c.critical, "motion": r.motion,
                         "contact_fraction": r.contact_fraction,
                         "tail_amplitude": r.tail_amplitude, "growth_rate": r.growth_rate,
                         "confidence": r.confidence,
                         "critical_speed_analytic": c.critical, "reason": r.reason,
                         "solver_failures": r.solver_failures,
                         "gap_pattern": r.gap_pattern, "force_pattern": r.force_pattern,
                         **{name: getattr(r, name) for name in Row.LIMITS},
                         "point": point})
    s = case.study
    equivalent = len(combos) * (equivalent_count(coarse, s.refine_tolerance) if s.adaptive
                                else len(coarse))
    info = {"keys": list(case.grid), "values": {k: list(v) for k, v in case.grid.items()},
            "combinations": len(combos), "speed_unit": s.speed_unit,
            "coarse_speeds": len(coarse), "adaptive": s.adaptive,
            "refine_tolerance": s.refine_tolerance if s.adaptive else None,
            "runs": len(rows), "equivalent_runs": equivalent,
            "computed": counts["computed"], "cached": counts["cached"],
            "structures": len({c.structure for c in combos}),
            "structures_computed": counts["structures_computed"],
            "engine": engine_name, "seconds": time.perf_counter() - start,
            "warnings": study_warnings(combos, rows)}
    return {"map": rows, "study": info}


def study_warnings(combos, rows: list[dict]) -> list[str]:
    """The atlas's failing regions the map's combinations stand in (contact.guard), each
    once with the values that reach it, and one line for the runs whose contact solver
    failed."""
    from contact import guard

    where: dict[str, list[str]] = {}
    for c in combos:
        at = format_values(c.values)
        for line in guard.warnings(guard.setup_of_case(c.case, map_point=True)):
            where.setdefault(line, []).append(at)
    lines = [f"{line} (at {'; '.join(ats)})" for line, ats in where.items()]
    failed = [r for r in rows if r.get("solver_failures", 0) > 0]
    if failed:
        method = "/".join(sorted({c.case.contact.method for c in combos}))
        lines += guard.failure_warnings([r["omega"] for r in failed],
                                        [r["solver_failures"] for r in failed], method)
    return lines


def _engine_name(engine, scheduler) -> str:
    if getattr(engine, "name", "") == "dask":
        where = scheduler or "LocalCluster"
        return f"dask ({where}, {engine.workers} worker{'s' * (engine.workers != 1)})"
    return f"local ({getattr(engine, 'workers', 1)} processes)"


def _maybe(value):
    """A CSV cell: the value, or empty where a record written before it lacks it."""
    return "" if value is None else value


def map_csv(case_name: str, fragment: dict, *, header: bool = True,
            keys: list[str] | None = None) -> str:
    """The map rows as CSV: the case, the varied keys, the speed in rad/s and rpm, then the
    motion and the run's numbers (SI). ``keys``: the key columns (default: the map's own;
    a key the map does not vary is an empty cell), so that several maps share one header."""
    keys = fragment["study"]["keys"] if keys is None else keys
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if header:
        w.writerow(["case", *keys, "omega_rad_s", "omega_rpm", "omega_ratio", "motion",
                    "contact_fraction", "tail_amplitude_m", "growth_rate_1_s", "confidence",
                    "critical_speed_analytic_rad_s",
                    "reason", "gap_pattern", "force_pattern",
                    *(f"{k}_{field_unit(k)}" for k in LIMIT_FIELDS), "point"])
    for r in fragment["map"]:
        w.writerow([case_name, *(_maybe(r.get(k)) for k in keys), r["omega"],
                    round(r["omega"] * _RPM, 3),
                    _maybe(r.get("omega_ratio")), r["motion"], r["contact_fraction"],
                    r["tail_amplitude"], _maybe(r.get("growth_rate")), r["confidence"],
                    r["critical_speed_analytic"], r["reason"], r.get("gap_pattern") or "",
                    r.get("force_pattern") or "",
                    *(_maybe(r.get(k)) for k in LIMIT_FIELDS), r["point"]])
    return buf.getvalue()


def motion_intervals(rows: list[dict]) -> list[tuple[str, float, float]]:
    """(motion, first speed, last speed) of each run of equal motions along one combination's
    speeds (rad/s), in order."""
    out: list[list] = []
    for r in sorted(rows, key=lambda r: r["omega"]):
        if out and out[-1][0] == r["motion"]:
            out[-1][2] = r["omega"]
        else:
            out.append([r["motion"], r["omega"], r["omega"]])
    return [tuple(x) for x in out]


def outputs(case: Case):
    return [case.out / "map.json", case.out / "map.csv"]


def run(case: Case, *, jobs: int = 1, progress: bool = False,
        scheduler: str | None = None) -> dict:
    fragment = run_study(case, jobs=jobs, scheduler=scheduler, progress=progress)
    info = fragment["study"]
    values = ", ".join(f"{k} = " + " ".join(format_value(v) for v in vs)
                       for k, vs in info["values"].items())
    print(f"  study: {values}; {info['runs']} runs ({info['computed']} computed now, "
          f"{info['cached']} cached), equivalent full grid {info['equivalent_runs']}, "
          f"{info['engine']}", file=sys.stderr)
    json_path, csv_path = outputs(case)
    with atomic_path(json_path) as tmp:
        tmp.write_text(json.dumps(fragment, indent=1))
    with atomic_path(csv_path) as tmp:
        tmp.write_text(map_csv(case.name, fragment))
    return fragment


# every section but the outputs, the limits and the calibration record, and the map's keys
# ("study" alone leaves them out)
STAGE = Stage(name="study", sections=tuple(n for n in SECTIONS
                                           if n not in ("outputs", "limits", "calibration")) +
              ("study.grid",), packages=("meshing", "beam", "fem", "rom", "contact"),
              inputs=lambda case: [], outputs=outputs, run=run, distributed=True)
