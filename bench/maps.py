"""Benchmark of a study map and of the distributed engine's overhead.

Prints one JSON object:

- ``map``: an adaptive map of ``--case`` (cases/paper-n22-k4) with the default basis over
  ``--key`` (default contact.friction, 20 values) and the rotation speed (a coarse grid of
  ``--coarse`` speeds over ``--speed-range`` in ``--unit``, 300-400 rad/s by default,
  bisected to ``--tolerance`` where the motion changes), run from scratch on a Dask
  LocalCluster of ``--jobs`` workers: the runs computed against the equivalent full grid, the
  wall time, the revolutions and the time step used;
- ``overhead``: the same ``--overhead-runs`` runs (short ones, ``--overhead-revolutions``)
  through a one-worker LocalCluster and in a direct loop in this process, median of
  ``--repeats``: the Dask overhead per run (submission, transfer of the run's file back,
  scheduling) and the cluster's start-up, apart;
- ``sweep`` (``--sweep``): the case's own 21-speed sweep (its keys as they are) on ``--jobs``
  local processes (the default of ``modalrub run``) and on a LocalCluster of as many workers.

    .venv/bin/python bench/maps.py [--jobs 2] [--revolutions 200] [--sweep] [--out DIR]
    .venv/bin/python bench/maps.py --case cases/paper-n22-k3 --key disk.curvature \
        --values 0.05,0.1,...,1 --fixed contact.friction=1 --unit critical \
        --speed-range 0.8,1.2 --tolerance 0.02

``--out DIR`` keeps the map's case directory (a rerun is then a cached, resumed map).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from contact.engine import DaskEngine  # noqa: E402
from contact.plan import time_step  # noqa: E402
from contact.sweep import run_sweep  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.stages import modes, rom, simulate  # noqa: E402
from modalrub.stages import study as study_stage  # noqa: E402
from rom import read_interface  # noqa: E402

CASE = ROOT / "cases" / "paper-n22-k4"


def _map_case(directory: Path, args) -> Path:
    """The case with the map's [time] and [study] keys (its own [study] replaced)."""
    text = (Path(args.case) / "case.toml").read_text()
    text = text.split("\n[study]")[0]  # the case's own sweep keys go: the map sets them
    values = ", ".join(f"{v:g}" for v in args.values)
    text += (f"\n[time]\nrevolutions = {args.revolutions:g}\n" if "[time]" not in text else "")
    lo, hi = args.speed_range
    text += (f'\n[study]\nspeed_unit = "{args.unit}"\nspeed_start = {lo:g}\n'
             f"speed_stop = {hi:g}\nspeed_count = {args.coarse}"
             f"\nadaptive = true\nrefine_tolerance = {args.tolerance:g}\n"
             f'\n[study.grid]\n"{args.key}" = [{values}]\n')
    for item in args.fixed:  # a key held at one value: a second grid key of one value
        key, _, value = item.partition("=")
        text += f'"{key.strip()}" = [{value.strip()}]\n'
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "case.toml").write_text(text)
    return directory


def bench_map(args) -> dict:
    keep = args.out is not None
    root = Path(args.out) if keep else Path(tempfile.mkdtemp(prefix="modalrub-map-"))
    try:
        case = load_case(_map_case(root / "map", args))
        if case.time.revolutions != args.revolutions:
            raise SystemExit("bench/maps.py: the case sets [time] itself; not a fair bench")
        start = time.perf_counter()
        with DaskEngine(None, args.jobs) as engine:
            startup = engine.startup_seconds
            fragment = study_stage.run_study(case, engine=engine, progress=args.progress)
        wall = time.perf_counter() - start
        info = fragment["study"]
        faces = [read_interface(p / "rom.npz")
                 for p in sorted((root / "map" / "out" / "points").glob("structure-*"))]
        omega = [r["omega"] for r in fragment["map"]]
        steps = sorted({time_step(f, simulate.settings(case), w)
                        for f in faces for w in (min(omega), max(omega))})
        face = faces[0]
        return {"case": Path(args.case).name, "basis": face.basis, "modes": face.n_modes,
                "key": args.key, "values": len(args.values), "fixed": args.fixed,
                "speeds": f"{args.speed_range[0]:g}-{args.speed_range[1]:g} {args.unit}",
                "coarse_speeds": args.coarse,
                "refine_tolerance": f"{args.tolerance:g} {args.unit}",
                "revolutions": args.revolutions,
                "time_step_s": {"derived": "min(0.5 * 2 / omega_max, 2 pi / (N Omega) / 100)",
                                "smallest": steps[0], "largest": steps[-1]},
                "runs_computed": info["computed"], "runs_cached": info["cached"],
                "equivalent_full_grid": info["equivalent_runs"],
                "equivalent_grid_shape": [len(args.values),
                                          info["equivalent_runs"] // len(args.values)],
                "fraction_of_full_grid": round(info["runs"] / info["equivalent_runs"], 3),
                "structures_computed": info["structures_computed"],
                "wall_seconds": round(wall, 1), "cluster_startup_seconds": round(startup, 2),
                "engine": info["engine"],
                "motions": {m: sum(r["motion"] == m for r in fragment["map"])
                            for m in {r["motion"] for r in fragment["map"]}}}
    finally:
        if not keep:
            shutil.rmtree(root, ignore_errors=True)


def _scratch_case(tmp: str):
    """(case, modal interface) of a copy of the paper case in ``tmp``, its modes and rom
    stages run there."""
    d = Path(tmp) / "c"
    d.mkdir()
    shutil.copy(CASE / "case.toml", d / "case.toml")
    case = load_case(d)
    modes.run(case)
    rom.run(case)
    return case, read_interface(rom.outputs(case)[0])


def bench_overhead(args) -> dict:
    """Per-run cost through a one-worker LocalCluster against a direct loop (same runs)."""
    with tempfile.TemporaryDirectory(prefix="modalrub-overhead-") as tmp:
        case, face = _scratch_case(tmp)
        settings = dataclasses.replace(simulate.settings(case),
                                       revolutions=args.overhead_revolutions)
        speeds = [300.0 + 100.0 * i / (args.overhead_runs - 1)
                  for i in range(args.overhead_runs)]
        task = study_stage._run_task
        task(face, settings, speeds[0])  # numba's kernels loaded in this process
        direct, dask, first = [], [], []
        for _ in range(args.repeats):
            t = time.perf_counter()
            for w in speeds:
                task(face, settings, w)
            direct.append(time.perf_counter() - t)
        startups = []
        for _ in range(args.repeats):
            with DaskEngine(None, 1) as engine:
                startups.append(engine.startup_seconds)
                shared = engine.share(face)
                t = time.perf_counter()
                engine.submit(task, shared, settings, speeds[0]).result()  # warm-up
                first.append(time.perf_counter() - t)
                t = time.perf_counter()
                pending = {engine.submit(task, shared, settings, w) for w in speeds}
                while pending:
                    for fut in engine.wait_any(pending):
                        pending.discard(fut)
                        fut.result()
                dask.append(time.perf_counter() - t)
        n = len(speeds)
        return {"runs": n, "revolutions": args.overhead_revolutions, "repeats": args.repeats,
                "direct_seconds_per_run": round(statistics.median(direct) / n, 4),
                "dask_seconds_per_run": round(statistics.median(dask) / n, 4),
                "dask_overhead_seconds_per_run": round(
                    (statistics.median(dask) - statistics.median(direct)) / n, 4),
                "cluster_startup_seconds": round(statistics.median(startups), 2),
                "first_task_seconds": round(statistics.median(first), 2)}


def bench_sweep(args) -> dict:
    """The case's own sweep on local processes and on a LocalCluster of as many workers."""
    with tempfile.TemporaryDirectory(prefix="modalrub-sweep-") as tmp:
        case, face = _scratch_case(tmp)
        speeds = simulate.speeds(case, face)
        out = {"speeds": len(speeds), "revolutions": case.time.revolutions, "jobs": args.jobs}
        t = time.perf_counter()
        local = run_sweep(face, simulate.settings(case), speeds, directory=Path(tmp) / "local",
                          jobs=args.jobs)
        out["local_processes_seconds"] = round(time.perf_counter() - t, 1)
        t = time.perf_counter()
        with DaskEngine(None, args.jobs) as engine:
            remote = run_sweep(face, simulate.settings(case), speeds,
                               directory=Path(tmp) / "dask", engine=engine)
        out["dask_local_cluster_seconds"] = round(time.perf_counter() - t, 1)
        out["same_motions"] = local.motion == remote.motion
        return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jobs", type=int, default=2, help="workers of the map (LocalCluster)")
    p.add_argument("--case", default=str(CASE), help="the case directory")
    p.add_argument("--key", default="contact.friction", help="the varied key")
    p.add_argument("--values", type=lambda s: [float(v) for v in s.split(",")],
                   default=[round(0.05 * i, 2) for i in range(20)],
                   help="its values, comma-separated (default: 0 to 0.95 by 0.05)")
    p.add_argument("--fixed", action="append", default=[], metavar="KEY=VALUE",
                   help="hold another key at a value (e.g. contact.friction=1)")
    p.add_argument("--coarse", type=int, default=6, help="coarse speeds over the range")
    p.add_argument("--speed-range", type=lambda s: [float(v) for v in s.split(",")],
                   default=[300.0, 400.0], help="first,last speed (in --unit)")
    p.add_argument("--unit", choices=("rad/s", "critical"), default="rad/s",
                   help="study.speed_unit: rad/s, or fractions of each value's Omega_ct")
    p.add_argument("--tolerance", type=float, default=5.0,
                   help="in --unit: bisection stops below it (default: 20 rad/s / 2^2, "
                        "equivalent to 21 speeds)")
    p.add_argument("--revolutions", type=float, default=200.0,
                   help="revolutions per run (the case's default: 200)")
    p.add_argument("--overhead-runs", type=int, default=8)
    p.add_argument("--overhead-revolutions", type=float, default=10.0)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--sweep", action="store_true", help="also time the 21-speed sweep")
    p.add_argument("--no-map", action="store_true", help="only the overhead (and --sweep)")
    p.add_argument("--progress", action="store_true", help="a progress bar on stderr")
    p.add_argument("--out", help="keep the map's case directory here (resumable)")
    args = p.parse_args()
    result = {"overhead": bench_overhead(args)}
    if args.sweep:
        result["sweep"] = bench_sweep(args)
    if not args.no_map:
        result["map"] = bench_map(args)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
