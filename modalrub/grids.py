"""Study grids: the combinations of values a map sweeps, each one a case checked like a case
file (:func:`grid_points`), and a grid given on the command line (:func:`with_grid`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import fields
from typing import get_type_hints

from modalrub.checks import (
    check_consistency,
    check_map_size,
    check_run_size,
    check_value,
    did_you_mean,
)
from modalrub.errors import CaseError
from modalrub.schema import MAP_KEYS, SECTIONS, Case, dotted_keys, format_value, format_values

__all__ = ["MAX_GRID_POINTS", "check_grid_values", "check_map", "grid_points", "key_field",
           "override", "with_grid"]

# keys a study grid may not vary: the speed axis and the map itself; the outputs change no result
_NOT_VARIED = {f"study.{k}": "it sets the speed axis of the map (vary the speeds with "
               "study.adaptive)" for k in ("speed_unit", "speeds", "speed_start", "speed_stop",
                                            "speed_count")}
_NOT_VARIED.update({f"study.{k}": "it defines the map itself" for k in MAP_KEYS})
MAX_GRID_POINTS = 10000  # combinations of a study grid's values


def key_field(path, dotted, *, label: str | None = None) -> tuple[str, str, type, dict]:
    """(section, key, type, schema entry) of a dotted case key ("contact.friction");
    CaseError naming ``label`` (by default the key) if there is no such key."""
    known = dotted_keys()
    if not isinstance(dotted, str) or dotted not in known:
        raise CaseError(path, label or str(dotted), "unknown key, expected a dotted name "
                        "section.key" + did_you_mean(str(dotted), known))
    section, name = dotted.split(".")
    cls = SECTIONS[section]
    f = next(f for f in fields(cls) if f.name == name)
    return section, name, get_type_hints(cls)[name], f.metadata


def check_grid_values(path, dotted, values, *, label: str | None = None) -> tuple:
    """The values of one grid key, validated as case.toml values of that key (CaseError
    naming ``label``, by default ``study.grid."KEY"``, and what was expected)."""
    label = label or f'study.grid."{dotted}"'
    _, _, typ, meta = key_field(path, dotted, label=label)
    if dotted in _NOT_VARIED or dotted.startswith(("outputs.", "limits.")):
        raise CaseError(path, label, "cannot be varied in a study: " + _NOT_VARIED.get(
            dotted, "the outputs change no result" if dotted.startswith("outputs.") else
            "the limits judge results and change none"))
    if not isinstance(values, list | tuple) or not values:
        raise CaseError(path, label, f"expected a non-empty list of values, got {values!r}")
    checked = []
    for v in values:
        v = check_value(path, label, v, typ, meta)
        if v in checked:
            raise CaseError(path, label, f"the value {format_value(v)} is given twice")
        checked.append(v)
    return tuple(checked)


def override(case: Case, values: dict) -> Case:
    """The case with some keys set ({dotted key: value}, values already checked), without a
    study grid: one point of a map. Not checked for consistency (see :func:`grid_points`)."""
    by_section: dict[str, dict] = {}
    for dotted, value in values.items():
        section, name = dotted.split(".")
        by_section.setdefault(section, {})[name] = value
    sections = {s: dataclasses.replace(getattr(case, s), **kv) for s, kv in by_section.items()}
    study = dataclasses.replace(sections.get("study", case.study), grid=())
    return case.replace(**{**sections, "study": study})


def grid_points(case: Case, *, path=None) -> list[tuple[dict, Case]]:
    """Every combination of the study grid's values (the first key varying slowest) with its
    case, each checked like a case file (CaseError naming the combination)."""
    grid = case.grid
    if not grid:
        return []
    count = math.prod(len(v) for v in grid.values())
    where = path if path is not None else case.path
    if count > MAX_GRID_POINTS:
        raise CaseError(where, "study.grid", f"{count} combinations of values (bound "
                        f"{MAX_GRID_POINTS})")
    points = []
    for combo in itertools.product(*grid.values()):
        values = dict(zip(grid, combo, strict=True))
        point = override(case, values)
        try:
            check_consistency(where, point)
        except CaseError as err:
            raise CaseError(where, "study.grid",
                            f"at {format_values(values)}: {err.key}: {err.message}") from None
        points.append((values, point))
    return points


def check_map(case: Case, points, *, path=None) -> None:
    """Refuse a map whose combinations together are absurd in time steps or result files
    (modalrub.checks.check_map_size; speeds in rad/s: the others are known with the modes).
    Called when the map is run, so that show and clean still read an existing one."""
    if case.study.speed_unit == "critical":
        return
    where = path if path is not None else case.path
    check_map_size(where, case, [check_run_size(where, point) for _, point in points])


def with_grid(case: Case, grid: dict, *, source: str = "--set") -> Case:
    """The case with grid keys added or replaced ({dotted key: [values]}, e.g. from the
    command line), checked as case.toml would be; errors name ``source`` and the key."""
    checked = {k: check_grid_values(source, k, v, label=k) for k, v in grid.items()}
    merged = {**case.grid, **checked}
    new = case.replace(study=dataclasses.replace(case.study, grid=tuple(merged.items())))
    check_consistency(source, new)  # the adaptive map's keys, now that it is one
    grid_points(new, path=source)
    return new


