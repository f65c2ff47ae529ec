"""The ``modalrub`` command line.

    modalrub run CASE... [--until STAGE] [--jobs N] [--force] [--set KEY=V1,V2,...]
                 [--scheduler ADDRESS]
    modalrub status CASE...
    modalrub clean CASE...
    modalrub show CASE... [--json | --csv | --map-csv]     (modalrub.show)
    modalrub export CASE... [--speed RAD_S] [--frames N]
    modalrub calibrate CASE [--targets K=OMEGA,...] [--out PATH]   (modalrub.calibration)
    modalrub schema [--output FILE]

Exit status: 0 success; 2 a bad case file or bad arguments (``modalrub.errors.InputError``),
or a case another process is running; 1 a fault of the environment (a full disk, no
permission, an unreachable scheduler), a damaged results file, or an internal error (a bug,
reported in one line with where it was raised).
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
from pathlib import Path

from modalrub.errors import CaseError, InputError, internal_error, wants_traceback
from modalrub.loading import load_case
from modalrub.pipeline import ORDER
from modalrub.reference import reference_markdown
from modalrub.schema import Case

__all__ = ["main"]


def _load_all(paths: list[str]) -> list[Case]:
    return [load_case(p) for p in paths]


def parse_set(items: list[str]) -> dict[str, list]:
    """``--set KEY=V1,V2,...`` options as {dotted key: [values]}: each value is read as a
    TOML value (``0.5``, ``3``, ``true``, ``"pair"``), or else taken as a string (``pair``);
    the values are checked by the schema (:func:`modalrub.grids.with_grid`)."""
    import tomllib

    grid: dict[str, list] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise CaseError("--set", item, "expected KEY=V1,V2,... (a dotted case key such "
                            "as contact.friction, then its values separated by commas)")
        values = []
        for token in (t.strip() for t in text.split(",")) if text.strip() else ():
            try:
                values.append(tomllib.loads(f"v = {token}")["v"])
            except tomllib.TOMLDecodeError:
                values.append(token)
        if key in grid:
            raise CaseError("--set", key, "given twice")
        grid[key] = values
    return grid


def _cmd_run(args) -> int:
    from modalrub import driver
    from modalrub.grids import with_grid

    if args.jobs < 1:
        raise InputError(f"--jobs: expected a positive integer, got {args.jobs}")
    cases = _load_all(args.case)
    if args.set:
        grid = parse_set(args.set)
        cases = [with_grid(c, grid) for c in cases]
    if args.scheduler is not None:  # an unreachable scheduler fails before anything runs
        from contact.engine import DaskEngine, EngineError

        try:
            DaskEngine(args.scheduler).close()
        except EngineError as err:  # the argument names no scheduler that can run
            raise InputError(str(err)) from None
    return driver.run_cases(cases, until=args.until, jobs=args.jobs, force=args.force,
                            scheduler=args.scheduler)


def _cmd_status(args) -> int:
    from modalrub import driver

    for case in _load_all(args.case):
        print(f"{case.name} ({case.directory}):")
        for st in driver.status(case):
            why = f"  ({'; '.join(st.reasons)})" if st.reasons else ""
            print(f"  {st.name:<9} {st.state}{why}")
    return 0


def _cmd_clean(args) -> int:
    from modalrub import driver

    for case in _load_all(args.case):
        removed = driver.clean(case)
        print(f"{case.name}: removed {len(removed)} entries from {case.out}")
    return 0


def _cmd_show(args) -> int:
    from modalrub.show import show

    return show(_load_all(args.case), as_json=args.json, as_csv=args.csv,
                map_csv=args.map_csv)


def _cmd_export(args) -> int:
    """ParaView files of a case's results into out/paraview/ (post.paraview)."""
    import os
    import shutil
    import tempfile

    import numpy as np

    from contact import read_sweep
    from modalrub.stages import modes as modes_stage
    from post.paraview import write_pair, write_tip_series
    from rom import read_modes

    if args.frames < 1:
        raise InputError(f"--frames: expected a positive integer, got {args.frames}")
    if args.speed is not None and not (math.isfinite(args.speed) and args.speed > 0):
        raise InputError(f"--speed: expected a speed in rad/s > 0, got {args.speed:g}")
    for case in _load_all(args.case):
        paths = modes_stage.outputs(case)
        if not all(p.is_file() for p in paths):
            raise InputError(f"{case.out}: no modes yet (run: modalrub run {case.directory} "
                             "--until modes)")
        sweep = read_sweep(case.out) if (case.out / "sim" / "sweep.npz").is_file() else None
        if sweep is not None and args.speed is not None:
            lo, hi = float(sweep.omega.min()), float(sweep.omega.max())
            slack = 0.005 + 1e-9 * hi  # the speeds as show prints them (.2f)
            if not lo - slack <= args.speed <= hi + slack:
                raise InputError(f"--speed: expected a swept speed of {case.name}, in "
                                 f"[{lo:.2f}, {hi:.2f}] rad/s, got {args.speed:g}")
        target = case.out / "paraview"
        # into a fresh folder renamed when complete: nothing half-written looks finished;
        # mkdtemp's folder is the user's alone (0700), the export's takes the umask
        tmp = Path(tempfile.mkdtemp(prefix=".paraview.", dir=case.out))
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o777 & ~umask)
        try:
            written = [write_pair(tmp / f"{m.name}-pair.vtu", m) for m in map(read_modes, paths)]
            if sweep is not None:
                if args.speed is not None:
                    index = int(np.argmin(np.abs(sweep.omega - args.speed)))
                else:  # the onset, else the middle of the sweep
                    crit = sweep.critical_speed_numerical
                    index = int(np.argmin(np.abs(sweep.omega - crit))) if crit is not None \
                        else len(sweep) // 2
                written.append(write_tip_series(
                    tmp / f"tips-{index:03d}.pvd", sweep.simulation(index),
                    tip_radius=case.disk.tip_radius, frames=args.frames))
            if target.exists():
                shutil.rmtree(target)
            os.replace(tmp, target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        names = ", ".join(p.name for p in written)
        speed = "" if sweep is None else f" (tips at {sweep.omega[index]:g} rad/s)"
        print(f"{case.name}: {target}: {names}{speed}")
    return 0


def _cmd_calibrate(args) -> int:
    from modalrub.calibration import command

    return command(load_case(args.case), targets=args.targets, out=args.out)


def _cmd_schema(args) -> int:
    text = reference_markdown()
    if args.output:
        Path(args.output).write_text(text + "\n")
    else:
        print(text)
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="modalrub",
        description="Predict blade-tip / casing modal interaction: for an engine case, the "
                    "rotation speeds at which the interaction is damped, sustained or "
                    "divergent.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    r = sub.add_parser("run", help="bring cases up to date, stage by stage",
                       description="Run the stages of each case that are not up to date "
                                   f"(stages in order: {', '.join(ORDER)}; 'mesh' only for "
                                   "model = 'fem', 'study' only with a study grid: "
                                   "[study.grid] or --set).")
    r.add_argument("case", nargs="+", help="case directory (holding case.toml) or file")
    r.add_argument("--until", choices=ORDER, help="stop after this stage")
    r.add_argument("--jobs", "-j", type=int, default=1,
                   help="worker processes for the speed sweep and for several cases")
    r.add_argument("--force", action="store_true", help="rerun stages even if up to date")
    r.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="a study over a case key (dotted, e.g. contact.friction=0,0.5,1): "
                        "the case's speeds are swept at each value (several --set: every "
                        "combination); adds to or replaces the case's [study.grid]")
    r.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run the sweep's and the study's runs on the Dask scheduler at "
                        "ADDRESS (e.g. tcp://HOST:8786); without it a study uses a Dask "
                        "LocalCluster of --jobs workers, a sweep --jobs local processes")
    r.set_defaults(func=_cmd_run)

    s = sub.add_parser("status", help="which stages are up to date, stale or missing, and why",
                       description="For each stage: up to date, stale (and why) or missing.")
    s.add_argument("case", nargs="+")
    s.set_defaults(func=_cmd_status)

    c = sub.add_parser("clean", help="delete a case's out/ folder",
                       description="Delete everything the driver made for the case (out/).")
    c.add_argument("case", nargs="+")
    c.set_defaults(func=_cmd_clean)

    w = sub.add_parser("show", help="the case's results in words",
                       description="Frequencies, critical speeds and the motion at each "
                                   "swept speed, from out/summary.json.")
    w.add_argument("case", nargs="+")
    form = w.add_mutually_exclusive_group()
    form.add_argument("--json", action="store_true",
                      help="the summary as JSON, one object per case and line")
    form.add_argument("--csv", action="store_true",
                      help="the speed sweeps as CSV, one header for every case (SI units, "
                           "speeds also in rpm and in Omega/Omega_ct)")
    form.add_argument("--map-csv", action="store_true",
                      help="the studies' maps as CSV, one header for every case (a column "
                           "per key any of them varies; out/map.csv is a case's own)")
    w.set_defaults(func=_cmd_show)

    e = sub.add_parser("export", help="ParaView files of the results",
                       description="Write out/paraview/: the retained pairs on each "
                                   "structure's mesh (VTU) and the blade-tip gaps and contact "
                                   "forces of one swept speed over time (a PVD series).")
    e.add_argument("case", nargs="+")
    e.add_argument("--speed", type=float, default=None,
                   help="rad/s: the swept speed nearest to it (default: the onset, else the "
                        "middle of the sweep)")
    e.add_argument("--frames", type=int, default=200, help="time frames of the series")
    e.set_defaults(func=_cmd_export)

    k = sub.add_parser("calibrate", help="fit a beam case's disk springs to critical speeds",
                       description="Fit the beam model's three disk springs (root "
                                   "tangential, root rotational, root-to-root coupling) so "
                                   "that the critical speeds Omega_ct(k) of the case's own "
                                   "geometry match targets, and write the case with them and "
                                   "a [calibration] record to a new file "
                                   "(docs/calibration.md).")
    k.add_argument("case", help="case directory (holding case.toml) or file")
    k.add_argument("--targets", metavar="K=OMEGA,...", default=None,
                   help="critical speeds in rad/s by nodal diameter, e.g. "
                        "3=301.56,4=343.58,5=390.37 (default: the case's "
                        "calibration.nodal_diameters and calibration.targets, the paper's "
                        "unless the case sets them)")
    k.add_argument("--out", "-o", metavar="PATH", default=None,
                   help="the file to write (default: CASE/case.calibrated.toml; the case's "
                        "own case.toml only when named here)")
    k.set_defaults(func=_cmd_calibrate)

    m = sub.add_parser("schema", help="the case.toml reference",
                       description="Print every case.toml key with its type, unit, default, "
                                   "allowed range and meaning (Markdown).")
    m.add_argument("--output", "-o", help="write to this file instead of the terminal")
    m.set_defaults(func=_cmd_schema)
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.func(args)
    except BrokenPipeError:  # the reader went away (modalrub show | head): nothing to say
        try:  # and none at exit either: stdout points nowhere from here on
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except OSError:
            pass
        return 1
    except InputError as err:  # a case file, an argument, a request the driver refuses
        print(f"modalrub: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as err:  # Ctrl-C: the workers are stopped; one line, 130
        if wants_traceback():
            raise
        done = f"{err}" if str(err).startswith("interrupted") else "interrupted"
        print(f"modalrub: {done}; what finished is kept, nothing unfinished (run again to "
              "go on)", file=sys.stderr)
        return 130
    except Exception as err:
        from modalrub.driver import FAULTS, CaseBusy

        if isinstance(err, CaseBusy):
            print(f"modalrub: {err}", file=sys.stderr)
            return 2
        if isinstance(err, FAULTS):  # the environment (disk, permissions), a damaged file
            print(f"modalrub: {err}", file=sys.stderr)
            return 1
        if wants_traceback():
            raise
        print(f"modalrub: {internal_error(err)}", file=sys.stderr)
        return 1


def entry() -> None:
    """The ``modalrub`` command: :func:`main`'s exit status. After Ctrl-C (130) the process
    ends without the interpreter's exit handlers: they join the stopped worker pool's
    threads, which could wait for ever on a pipe a stopped worker left half-read (about once
    in a few dozen interrupts under load). By then what finished is written and the workers
    are stopped. multiprocessing's own finalizers that do not join (exit priority 0 and
    above) still run: they unlink the pool's semaphores, which the resource tracker would
    otherwise report as leaked, in three more lines after the one."""
    code = main()
    if code == 130:
        import multiprocessing.util
        with contextlib.suppress(Exception):
            multiprocessing.util._run_finalizers(0)
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(130)
    sys.exit(code)


if __name__ == "__main__":
    entry()
