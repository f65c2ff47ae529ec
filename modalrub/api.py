"""modalrub from Python: load a case, derive others, run them and read their results.

    import modalrub

    case = modalrub.Case.load("cases/paper-n22-k4")
    quick = case.with_values({"time.revolutions": 50, "study.speeds": [325.0, 330.0]},
                             directory="scratch/quick")
    quick.run(jobs=2)
    res = quick.results()
    [(row.omega, row.motion) for row in res.rows]

The calls check what they are given as the command line does (a bad key or value is a
``modalrub.InputError`` naming it), run through the same staged driver (each stage reruns
only when its inputs changed), and never hand back results that a rerun would replace
(:meth:`Case.results` raises :class:`StaleResults` instead, unless asked not to).
A derived case is a directory of its own with its case.toml written out, so that the
command line (``modalrub show``, ``modalrub run``) sees the same case.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from modalrub import schema
from modalrub.checks import check_consistency, check_value
from modalrub.errors import CaseError, InputError

__all__ = ["Case", "Results", "RunFailed", "StaleResults"]


class StaleResults(RuntimeError):
    """The case's results are missing or older than the case or the code (which stages, and
    why)."""


class RunFailed(RuntimeError):
    """A run of the driver did not complete (its messages were printed)."""


@dataclass(frozen=True)
class Results:
    """What a run of a case gives.

    summary : summary.json as a dict; sweep : the speed sweep (``contact.SweepResult``, with
    each speed's run file), or None without one; rows : the sweep's rows
    (``contact.results.Row``: motion, amplitudes, patterns, stresses, ...), in speed order;
    map : a study's rows (dicts, as summary.json's "map") or None.
    """

    summary: dict
    sweep: Any
    rows: tuple
    map: list | None


class Case:
    """A validated case and its directory (results in ``directory / "out"``)."""

    def __init__(self, spec: schema.Case):
        self.spec = spec

    @classmethod
    def load(cls, path: str | Path) -> Case:
        """The case of ``path`` (a directory holding case.toml, or the file), checked like
        ``modalrub run`` checks it."""
        from modalrub.loading import load_case

        return cls(load_case(path))

    def __repr__(self) -> str:
        return f"modalrub.Case({str(self.directory)!r})"

    @property
    def directory(self) -> Path:
        return self.spec.directory

    @property
    def name(self) -> str:
        return self.spec.name

    def value(self, dotted: str) -> Any:
        """A key's value ("contact.friction"), the default where the file leaves it out."""
        from modalrub.grids import key_field

        section, key, _, _ = key_field(self.spec.path, dotted)
        return getattr(getattr(self.spec, section), key)

    def with_values(self, values: Mapping[str, Any], directory: str | Path, *,
                    grid: Mapping[str, Sequence] | None = None,
                    overwrite: bool = False) -> Case:
        """A new case: this one with ``values`` ({dotted key: value}) set and, with ``grid``
        ({dotted key: [values]}), a study grid, each checked as case.toml would be. Its
        case.toml is written in ``directory`` (created); a different case already there is
        refused unless ``overwrite`` (its out/ is then stale and rerun by :meth:`run`)."""
        from modalrub.grids import check_grid_values, grid_points, key_field
        from modalrub.loading import case_text, parse_case

        directory = Path(directory).resolve()
        target = directory / "case.toml"
        if directory == self.directory:
            raise InputError(f"{target}: the derived case needs a directory of its own "
                             f"(this case's is {self.directory})")
        spec = self.spec
        by_section: dict[str, dict] = {}
        for dotted, value in values.items():
            section, key, typ, meta = key_field(target, dotted)
            if key == "grid":
                raise CaseError(target, dotted, "give a study grid as grid=")
            if typ is list and isinstance(value, tuple):  # as a case spells a list
                value = list(value)
            by_section.setdefault(section, {})[key] = check_value(target, dotted, value, typ,
                                                                  meta)
        spec = spec.replace(path=target, **{
            s: dataclasses.replace(getattr(spec, s), **kv) for s, kv in by_section.items()})
        if grid is not None:
            checked = tuple((k, check_grid_values(target, k, list(v), label=k))
                            for k, v in grid.items())
            spec = spec.replace(study=dataclasses.replace(spec.study, grid=checked))
        check_consistency(target, spec)
        grid_points(spec, path=target)
        text = case_text(spec, header=f"derived from {self.spec.path} by modalrub.Case."
                                      f"with_values: {json.dumps(dict(values))}"
                                      + ("" if grid is None else
                                         f", grid {json.dumps(dict(grid))}"))
        if parse_case(text, target) != spec:  # pragma: no cover - a serialiser bug
            raise RuntimeError("case_text does not read back to the same case")
        if target.is_file() and not overwrite and parse_case(target.read_text(), target) \
                != spec:
            raise InputError(f"{target}: a different case is already there (overwrite=True "
                             "to replace it)")
        directory.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name("case.toml.tmp")
        tmp.write_text(text)
        tmp.replace(target)
        return Case(spec)

    def run(self, *, until: str | None = None, jobs: int = 1, force: bool = False,
            progress: bool = False) -> Case:
        """Bring the case up to date, stage by stage (as ``modalrub run``); RunFailed if a
        stage fails (its messages printed, nothing computed before lost)."""
        from modalrub import driver

        if driver.run_case(self.spec, until=until, jobs=jobs, force=force,
                           progress=progress) != 0:
            raise RunFailed(f"{self.directory}: the run did not complete (see above)")
        return self

    def status(self) -> dict[str, str]:
        """{stage: "up to date", "stale (why)" or "missing"}, in order."""
        from modalrub import driver

        return {s.name: s.state + (f" ({'; '.join(s.reasons)})" if s.reasons else "")
                for s in driver.status(self.spec)}

    def results(self, *, allow_stale: bool = False) -> Results:
        """The case's results. StaleResults if a stage they come from is missing or stale
        (the case or the code changed since), unless ``allow_stale``."""
        from contact import read_sweep
        from modalrub import driver

        if not allow_stale:
            behind = [s for s in driver.status(self.spec)
                      if s.state != "up to date" and s.name != "report"]
            if behind:
                raise StaleResults(f"{self.directory}: " + ", ".join(
                    f"{s.name} {s.state}" + (f" ({'; '.join(s.reasons)})" if s.reasons else "")
                    for s in behind) + " (run() brings them up to date)")
        path = driver.summary_path(self.spec)
        if not path.is_file():
            raise StaleResults(f"{path}: no results yet (run() computes them)")
        summary = json.loads(path.read_text())
        sweep = read_sweep(self.spec.out) if (self.spec.out / "sim" / "sweep.npz").is_file() \
            else None
        rows = () if sweep is None else tuple(sorted(sweep.rows(), key=lambda r: r.omega))
        return Results(summary=summary, sweep=sweep, rows=rows, map=summary.get("map"))

