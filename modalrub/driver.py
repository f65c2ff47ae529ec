"""The make-style driver: each case's stages as doit tasks.

A stage is up to date when the case sections it reads, the source of the packages it runs, the
files it reads and the files it wrote are all unchanged since it last succeeded (content
hashes, not timestamps: doit's MD5 checker for the inputs, a hash of each output recorded by
the task itself). The task database lives in the case's ``out/`` (``out/.doit.sqlite``;
``modalrub.taskdb``), so deleting ``out/`` starts afresh. Stages write to temporary names and
rename when complete, and doit records a task only after it succeeded, so an interrupted run
leaves nothing that is taken as finished.

The bookkeeping names files relative to the case directory, so a case can be copied or moved
with its ``out/``. Damaged bookkeeping is never trusted: a task database that cannot be read
is rebuilt (every stage reruns), and a stage whose summary fragment (``out/.stages/``) is
missing or differs from the one recorded is stale.

``out/summary.json`` gathers the summary fragments of the stages that are up to date; it is
rewritten after every run.

What a run prints, on stdout: the case's name, then a line as each stage starts and one as it
ends (``modalrub.console``); a failure's message goes to stderr. When several cases run
(``run_cases``), every line of a case, its stages' included, starts with the case's name
instead (``paper-n22-k4:   run  simulate``), so that the lines of cases run side by side can be
told apart; progress bars are then off. Where stderr is not a terminal, the sweep of a case
run alone prints a line per finished speed instead, with an estimate of the time left.

A failing stage is one line on stderr, and its class gives the run's exit status: an
``InputError`` (the stage refused its input) 2; a fault of the environment or of a stored file
(:data:`FAULTS`) 1; anything else is a bug, an internal error naming where it was raised
(``modalrub.errors``), 1.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import multiprocessing
import os
import sys
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from doit.cmd_base import TaskLoader2
from doit.dependency import Dependency, MD5Checker
from doit.doit_cmd import DoitMain
from doit.exceptions import TaskFailed
from doit.task import Task

from contact.engine import EngineError
from modalrub import provenance
from modalrub.console import Reporter, prefixed_output, prefixes, stage_line
from modalrub.errors import InputError, internal_error, wants_traceback
from modalrub.pipeline import ORDER, stages_for
from modalrub.schema import Case
from modalrub.stages import Stage, StageNotImplemented
from modalrub.taskdb import ReadOnlyDB, TaskDB, damaged_db
from rom.files import DamagedFileError, atomic_path, file_digest

__all__ = ["FAULTS", "CaseBusy", "InputFailed", "RequestRefused", "StageStatus", "clean",
           "run_case", "run_cases", "status", "summary_path"]

_DB = ".doit.sqlite"
_FRAGMENTS = ".stages"


class CaseBusy(RuntimeError):
    """Another process is running this case."""


class RequestRefused(InputError):
    """A request the driver refuses: a stage the case does not have, an ``out/`` it did not
    make."""


# Faults of the environment (a full disk, no permission, an unreachable scheduler) or of a
# stored file, and a stage that cannot run for the case: one line, exit status 1
FAULTS = (OSError, DamagedFileError, EngineError, StageNotImplemented)


class InputFailed(TaskFailed):
    """A stage that refused its input (an InputError): the run's exit status is 2."""


def summary_path(case: Case) -> Path:
    return case.out / "summary.json"


def _fragment_path(case: Case, stage: Stage) -> Path:
    return case.out / _FRAGMENTS / f"{stage.name}.json"


def _fingerprint(case: Case, stage: Stage) -> dict:
    """What the stage's result depends on besides its input files."""
    return {"sections": {name: case.section_digest(name) for name in stage.sections},
            "code": stage.code_digest()}


def _read_fragment(path: Path) -> dict:
    """A stage's summary fragment; DamagedFileError naming the file if it is not a JSON
    object."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise DamagedFileError(f"{path}: not a readable summary fragment ({err})") from None
    if not isinstance(data, dict):
        raise DamagedFileError(f"{path}: not a readable summary fragment (not a JSON "
                               "object)")
    return data


def _changes(case: Case, stage: Stage, values: dict, fingerprint: dict) -> list[str]:
    """Why a stage that ran before is stale, from the values doit saved for it.

    Output names are relative to ``out/`` (absolute in the records of older versions).
    """
    why = []
    old = values.get("fingerprint")
    old = old if isinstance(old, dict) else {}
    sections = old.get("sections") if isinstance(old.get("sections"), dict) else {}
    changed = [n for n, d in fingerprint["sections"].items() if sections.get(n) != d]
    if changed:
        why.append("case changed: [" + "], [".join(changed) + "]")
    if old.get("code") != fingerprint["code"]:
        why.append("code changed")
    outputs = values.get("outputs")
    if not isinstance(outputs, dict) or not outputs:
        why.append("no record of the outputs")
        outputs = {}
    for name, digest in outputs.items():
        path = case.out / name
        if Path(name).is_absolute() and case.out not in path.parents:
            why.append(f"recorded for another directory: {path.name}")
        elif not path.is_file():
            why.append(f"output missing: {path.name}")
        elif file_digest(path) != digest:
            why.append(f"output modified: {path.name}")
    frag = _fragment_path(case, stage)
    where = frag.relative_to(case.out)
    if not frag.is_file():
        why.append(f"bookkeeping missing: {where}")
    elif "fragment" in values:
        if file_digest(frag) != values["fragment"]:
            why.append(f"bookkeeping modified: {where}")
    else:  # a record of an older version: the fragment must at least be readable
        try:
            _read_fragment(frag)
        except DamagedFileError:
            why.append(f"bookkeeping damaged: {where}")
    return why


def _uptodate(case: Case, stage: Stage, fingerprint: dict):
    """doit uptodate callable: the case sections, the code, the outputs and the summary
    fragment are as recorded."""
    def check(task, values):
        return bool(values) and not _changes(case, stage, values, fingerprint)
    return check


def _action(case: Case, stage: Stage, jobs: int, progress: bool | str, fingerprint: dict,
            stderr, named: bool = True, scheduler: str | None = None):
    who = f"{case.name}: {stage.name}" if named else stage.name
    hook = sys.unraisablehook
    start = time.perf_counter()
    try:
        # the stage writes to the caller's stderr, not to doit's wrapper of it (which has no
        # encoding or terminal size: progress bars would fall back to ASCII)
        with contextlib.redirect_stderr(stderr):
            extra = {"scheduler": scheduler} if stage.distributed else {}
            fragment = stage.run(case, jobs=jobs, progress=progress, **extra)
    except Exception as err:
        # the failure's one line is the message: objects the error leaves half-closed (a
        # zip file on a full disk) must not print "Exception ignored" when they are freed
        sys.unraisablehook = lambda unraisable: None
        if isinstance(err, InputError):
            return InputFailed(f"{who}: {err}")
        if isinstance(err, OSError) and not err.filename:  # name where it was writing
            return TaskFailed(f"{who}: {case.out}: {err.strerror or err}")
        if isinstance(err, FAULTS):
            return TaskFailed(f"{who}: {err}")
        if wants_traceback():
            raise
        return TaskFailed(f"{who}: {internal_error(err)}")  # a bug
    finally:
        sys.unraisablehook = hook
    missing = [str(p) for p in stage.outputs(case) if not p.is_file()]
    if missing:  # a stage that did not write what it declares must not look finished
        return TaskFailed(f"{who}: did not write {', '.join(missing)}")
    frag = _fragment_path(case, stage)
    # how the stage ran, gathered into summary.json's "provenance" (write_summary)
    fragment = dict(fragment, provenance={"seconds": round(time.perf_counter() - start, 3),
                                          "finished": provenance.now(), **provenance.source()})
    try:
        with atomic_path(frag) as tmp:
            tmp.write_text(json.dumps(fragment, indent=1))
        return {"fingerprint": fingerprint, "fragment": file_digest(frag),
                "outputs": {str(p.relative_to(case.out)): file_digest(p)
                            for p in stage.outputs(case)}}
    except OSError as err:
        return TaskFailed(f"{who}: {err}")


def _tasks(case: Case, *, jobs: int = 1, progress: bool | str = False,
           named: bool = True, scheduler: str | None = None) -> list[Task]:
    """The case's stages as doit tasks; ``named``: failure messages start with the case's
    name (not when every line already does); ``scheduler``: the Dask scheduler of the
    stages whose runs can be distributed."""
    stderr = sys.stderr  # the caller's, before doit wraps it
    tasks = []
    previous = None
    for stage in stages_for(case):
        fingerprint = _fingerprint(case, stage)
        tasks.append(Task(
            name=stage.name,
            actions=[(_action, (case, stage, jobs, progress, fingerprint, stderr, named,
                                scheduler))],
            file_dep=[str(p) for p in stage.inputs(case)],
            targets=[str(p) for p in stage.outputs(case)],
            task_dep=[previous] if previous else [],
            uptodate=[_uptodate(case, stage, fingerprint)],
            verbosity=2,
            doc=(Stage.__doc__ or "").splitlines()[0],
        ))
        previous = stage.name
    return tasks


class _Loader(TaskLoader2):
    def __init__(self, case: Case, tasks: list[Task], reporter: Reporter):
        super().__init__()
        self.case, self.tasks, self.reporter = case, tasks, reporter

    def setup(self, opt_values):
        pass

    def load_doit_config(self):
        return {"dep_file": str(self.case.out / _DB), "backend": "modalrub",
                "reporter": self.reporter, "check_file_uptodate": "md5"}

    def load_tasks(self, cmd, pos_args):
        return self.tasks


@contextlib.contextmanager
def _case_lock(case: Case) -> Iterator[None]:
    case.out.mkdir(parents=True, exist_ok=True)
    with open(case.out / ".lock", "w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise CaseBusy(f"{case.directory}: another modalrub process is running this "
                           "case") from None
        yield


def _selected(case: Case, until: str | None) -> list[str]:
    names = [s.name for s in stages_for(case)]
    if until is None:
        return names
    if until not in ORDER:
        raise RequestRefused(f"unknown stage '{until}' (stages: {', '.join(ORDER)})")
    if until not in names:
        why = "a case without a study grid ([study.grid] or --set)" if until == "study" \
            else f"model = '{case.model.type}'"
        raise RequestRefused(f"{case.name}: the {until} stage is not part of {why} "
                             f"(stages: {', '.join(names)})")
    return names[: names.index(until) + 1]


def run_case(case: Case, *, until: str | None = None, jobs: int = 1, force: bool = False,
             progress: bool | str | None = None, prefix: str | None = None,
             scheduler: str | None = None) -> int:
    """Bring one case up to date (to ``until``); returns 0 on success, 2 when a stage refused
    its input (an InputError), 1 on any other failure.

    ``progress``: True, progress bars for long stages; "lines", a line per finished speed
    of a sweep; False, neither; by default bars when stderr is a terminal, else lines.
    ``prefix`` starts every line the case's run prints, its stages' included, in place of
    the line with the case's name (module docstring). ``scheduler``: the address of a Dask
    scheduler for the sweep's and the study's runs (``contact.engine``).
    """
    if prefix is None:
        return _run_case(case, until=until, jobs=jobs, force=force, progress=progress,
                         scheduler=scheduler)
    with prefixed_output(prefix):
        return _run_case(case, until=until, jobs=jobs, force=force, progress=progress,
                         named=False, scheduler=scheduler)


def _run_case(case: Case, *, until: str | None, jobs: int, force: bool,
              progress: bool | str | None, named: bool = True,
              scheduler: str | None = None) -> int:
    if progress is None:  # bars on a terminal, else a line per finished speed
        progress = True if sys.stderr.isatty() else "lines"
    selected = _selected(case, until)
    if named:
        print(f"{case.name}:", flush=True)
    writable = case.out if case.out.exists() else case.directory
    if not os.access(writable, os.W_OK):  # a read-only case: fine if nothing is to run
        todo = [s for s in status(case) if s.name in selected and s.state != "up to date"]
        if force or todo:
            raise PermissionError(f"{writable}: not writable, and " + (
                "--force reruns every stage" if force else
                f"the {todo[0].name} stage needs to run ({todo[0].state})"))
        for name in selected:
            print(stage_line("ok", name, " (up to date)"), end="")
        return 0
    reporter = Reporter(sys.stdout, {"failure_verbosity": 0})
    with _case_lock(case):
        # temporaries of an interrupted run: no process owns them while we hold the lock
        for tmp in case.out.rglob(".*.tmp"):
            tmp.unlink()
        db = case.out / _DB
        why = damaged_db(db)
        if why is not None:  # nothing in it can be trusted: every stage reruns
            print(f"  {db.relative_to(case.directory)} is damaged ({why}): rebuilt, every "
                  "stage reruns", flush=True)
            db.unlink()
            for extra in (db.with_name(db.name + "-journal"), db.with_name(db.name + "-wal")):
                extra.unlink(missing_ok=True)
        if force:  # every stage reruns: nothing of an interrupted sweep is kept either
            from contact.results import RESUME_FILE

            for record in case.out.rglob(RESUME_FILE):
                record.unlink()
        tasks = _tasks(case, jobs=jobs, progress=progress, named=named, scheduler=scheduler)
        args = ["run", *(["--always-execute"] if force else []), *selected]
        main = DoitMain(_Loader(case, tasks, reporter), config_filenames=(),
                        extra_config={"BACKEND": {"modalrub": "modalrub.taskdb:TaskDB"}})
        code = main.run(args)
        # the bookkeeping that could not be written (a full disk): one line; what the stages
        # wrote stays, and what is not recorded runs again next time
        unwritten = []
        unsaved = TaskDB.unsaved.pop(str(db.resolve()), None)
        if unsaved is not None:
            unwritten.append(f"{db.relative_to(case.directory)} ({unsaved})")
        try:
            write_summary(case)
        except OSError as err:
            unwritten.append(f"{summary_path(case).relative_to(case.directory)} "
                             f"({err.strerror or err})")
        if unwritten:
            print(f"modalrub: {case.name}: not updated: {', '.join(unwritten)}; what they do "
                  "not record runs again next time", file=sys.stderr, flush=True)
            code = code or 1
    if code == 0:
        return 0
    refused = any(isinstance(f["exception"], InputFailed) for f in reporter.failures)
    return 2 if refused else 1


def _run_case_quiet(case, until, jobs, force, prefix, scheduler=None):
    return run_case(case, until=until, jobs=jobs, force=force, progress=False, prefix=prefix,
                    scheduler=scheduler)


def run_cases(cases: list[Case], *, until: str | None = None, jobs: int = 1,
              force: bool = False, scheduler: str | None = None) -> int:
    """Run several cases; with ``jobs`` > 1 and several cases, cases run side by side.

    With several cases every line starts with its case's name and there are no progress
    bars (module docstring); a single case prints as :func:`run_case`.
    """
    for case in cases:
        _selected(case, until)  # bad --until fails before anything runs
    if len(cases) == 1:
        codes = [run_case(cases[0], until=until, jobs=jobs, force=force,
                          scheduler=scheduler)]
    elif jobs == 1:
        codes = [run_case(c, until=until, jobs=jobs, force=force, progress=False, prefix=p,
                          scheduler=scheduler)
                 for c, p in zip(cases, prefixes([c.name for c in cases]), strict=True)]
    else:
        workers = min(jobs, len(cases))
        per_case = max(1, jobs // workers)
        # forkserver: no fork of a process that may hold threads (numba, BLAS)
        with ProcessPoolExecutor(workers,
                                 mp_context=multiprocessing.get_context("forkserver")) as pool:
            codes = list(pool.map(_run_case_quiet, cases, [until] * len(cases),
                                  [per_case] * len(cases), [force] * len(cases),
                                  prefixes([c.name for c in cases]), [scheduler] * len(cases)))
    return max(codes, default=0)


@dataclass(frozen=True)
class StageStatus:
    """A stage's state: "up to date", "stale" (will rerun) or "missing" (never run)."""

    name: str
    state: str
    reasons: tuple[str, ...]


def _describe(case: Case, stage: Stage, reasons: dict, values: dict,
              fingerprint: dict) -> list[str]:
    out = []
    for key, arg in reasons.items():
        if key == "uptodate_false":
            out += _changes(case, stage, values, fingerprint)
        elif key == "missing_target":
            out.append("missing " + ", ".join(Path(p).name for p in arg))
        elif key == "changed_file_dep":
            out.append("input changed: " + ", ".join(Path(p).name for p in arg))
        elif key == "missing_file_dep":
            out.append("input missing: " + ", ".join(Path(p).name for p in arg))
        elif key == "has_no_dependencies":
            continue
        else:
            out.append(key.replace("_", " "))
    return out


def status(case: Case) -> list[StageStatus]:
    """What ``run`` would do for each stage, and why."""
    tasks = _tasks(case)
    db = case.out / _DB
    if not db.exists():
        return [StageStatus(t.name, "missing", ("never run",)) for t in tasks]
    why = damaged_db(db)
    if why is not None:
        return [StageStatus(t.name, "stale", (f"{_DB} damaged ({why}); run rebuilds it",))
                for t in tasks]
    dep = Dependency(ReadOnlyDB, str(db), checker_cls=MD5Checker)
    try:
        by_name = {t.name: t for t in tasks}
        result, upstream_stale = [], False
        for stage, t in zip(stages_for(case), tasks, strict=True):
            t.init_options()
            s = dep.get_status(t, by_name, get_log=True)
            values = dep.get_values(t.name)
            never = values == {}
            if s.status == "up-to-date" and not upstream_stale:
                result.append(StageStatus(t.name, "up to date", ()))
                continue
            if never:
                result.append(StageStatus(t.name, "missing", ("never run",)))
            else:
                reasons = (_describe(case, stage, s.reasons, values,
                                     _fingerprint(case, stage))
                           if s.status != "up-to-date" else [])
                if upstream_stale:
                    reasons.append("an earlier stage will rerun")
                result.append(StageStatus(t.name, "stale", tuple(reasons)))
            upstream_stale = True
    finally:
        dep.close()
    return result


def write_summary(case: Case) -> dict:
    """Rewrite out/summary.json from the fragments of the stages that are up to date."""
    merged = {"case": case.name, "stages": {}, "provenance": {"written": provenance.now(),
                                                              **provenance.source(),
                                                              "stages": {}}}
    for st, stage in zip(status(case), stages_for(case), strict=True):
        merged["stages"][st.name] = st.state
        if st.state == "up to date":  # its fragment is the one recorded
            fragment = _read_fragment(_fragment_path(case, stage))
            ran = fragment.pop("provenance", None)
            if ran is not None:
                merged["provenance"]["stages"][st.name] = ran
            merged.update(fragment)
    with atomic_path(summary_path(case)) as tmp:
        tmp.write_text(json.dumps(merged, indent=1) + "\n")
    return merged


def clean(case: Case) -> list[Path]:
    """Remove everything the driver made for a case (its ``out/``).

    An ``out/`` without the driver's bookkeeping (``.doit.sqlite``, ``.stages/`` or
    ``.lock``) is not the driver's and is refused (:class:`RequestRefused`).
    """
    import shutil

    removed = []
    if case.out.exists():
        if not case.out.is_dir() or not any((case.out / n).exists()
                                            for n in (_DB, _FRAGMENTS, ".lock")):
            raise RequestRefused(f"{case.out}: not made by modalrub (no {_DB}, "
                                 f"{_FRAGMENTS}/ or .lock), not removed")
        with _case_lock(case):
            for p in sorted(case.out.iterdir()):
                if p.name == ".lock":
                    continue
                shutil.rmtree(p) if p.is_dir() else p.unlink()
                removed.append(p)
        (case.out / ".lock").unlink(missing_ok=True)
        with contextlib.suppress(OSError):
            case.out.rmdir()
    return removed
