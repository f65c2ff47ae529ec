"""Reading a case: a case.toml file (:func:`load_case`) or its text (:func:`parse_case`) into a
validated :class:`~modalrub.schema.Case`, every problem a ``modalrub.errors.CaseError`` that
names the file, the key and what was expected; and writing one (:func:`case_text`).
"""

from __future__ import annotations

import json
import stat
import tomllib
from dataclasses import MISSING, fields
from pathlib import Path
from typing import Any, get_type_hints

from modalrub.checks import check_consistency, check_value, did_you_mean
from modalrub.errors import CaseError
from modalrub.grids import check_grid_values, grid_points
from modalrub.schema import SECTIONS, Case, expected

__all__ = ["MAX_CASE_FILE", "case_text", "load_case", "parse_case"]


def _grid_table(path, dotted: str, value: Any, meta: dict) -> tuple:
    """The ``[study.grid]`` table as ((dotted key, (values...)), ...), each key's values
    checked as that key's (:func:`modalrub.grids.check_grid_values`)."""
    if not isinstance(value, dict):
        raise CaseError(path, dotted, f"expected {expected(meta, dict)}, got {value!r}")
    # "contact.friction" = [...] (a quoted key) or contact.friction = [...] (TOML's dotted
    # key: a table contact holding friction): the same grid key
    flat = []
    for k, v in value.items():
        if isinstance(v, dict):
            flat += [(f"{k}.{k2}", v2) for k2, v2 in v.items()]
        else:
            flat.append((k, v))
    keys = [k for k, _ in flat]
    for k in keys:
        if keys.count(k) > 1:
            raise CaseError(path, f'study.grid."{k}"', "given twice (quoted and as a "
                            "dotted key)")
    return tuple((k, check_grid_values(path, k, v)) for k, v in flat)


def _build_section(path, name: str, cls: type, table: Any):
    if not isinstance(table, dict):
        raise CaseError(path, name, "expected a table (a [section])")
    hints = get_type_hints(cls)
    known = {f.name: f for f in fields(cls)}
    for k in table:
        if k not in known:
            raise CaseError(path, f"{name}.{k}", "unknown key" + did_you_mean(k, known))
    values = {}
    for k, v in table.items():
        typ, meta = hints[k], known[k].metadata
        values[k] = _grid_table(path, f"{name}.{k}", v, meta) if typ is dict else \
            check_value(path, f"{name}.{k}", v, typ, meta)
    return cls(**values)


def parse_case(text: str, path: str | Path = "case.toml") -> Case:
    """Validate the TOML text of a case file. Raises :class:`CaseError`."""
    path = Path(path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(path, "", f"not valid TOML: {err}") from None
    for name in raw:
        if name not in SECTIONS:
            raise CaseError(path, name, "unknown section" + did_you_mean(name, SECTIONS))
    sections = {name: _build_section(path, name, cls, raw.get(name, {}))
                for name, cls in SECTIONS.items()}
    case = Case(path=path.resolve(), **sections)
    check_consistency(path, case)
    grid_points(case, path=path)
    return case


MAX_CASE_FILE = 1 << 20  # bytes; a case file is a page of TOML


def load_case(path: str | Path) -> Case:
    """Read and validate a case: a case.toml file or a directory holding one.

    The file must be a regular file named case.toml (its directory is the case, and out/
    beside it is the case's), at most a MiB; a device or a FIFO is refused before it is
    opened.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "case.toml"
    try:
        info = path.stat()
    except FileNotFoundError:
        raise CaseError(path, "", "no such case file") from None
    except OSError as err:
        raise CaseError(path, "", f"cannot read: {err.strerror}") from None
    if not stat.S_ISREG(info.st_mode):
        raise CaseError(path, "", "not a regular file (a case is a directory holding "
                        "case.toml)")
    if path.name != "case.toml":
        raise CaseError(path, "", "expected a file named case.toml (a case is a directory "
                        "holding case.toml; its results go to out/ beside it)")
    if info.st_size > MAX_CASE_FILE:
        raise CaseError(path, "", f"{info.st_size} bytes: too large for a case file (at most "
                        f"{MAX_CASE_FILE})")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseError(path, "", "no such case file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise CaseError(path, "", f"cannot read: {err}") from None
    return parse_case(text, path)


def _toml(value) -> str:
    """A checked value as TOML: floats to the last digit (repr), so that the file reads back
    to the same case."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, tuple):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return str(value)


def case_text(case: Case, *, header: str = "") -> str:
    """The case as case.toml text: every key that differs from its default, section by
    section (:func:`parse_case` reads it back to the same case). ``header``: comment lines
    to put first."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    for name, cls in SECTIONS.items():
        section = getattr(case, name)
        changed = [(f.name, getattr(section, f.name)) for f in fields(cls)
                   if getattr(section, f.name) != _default(f)]
        table = [(k, v) for k, v in changed if k != "grid"]
        if table:
            lines += ["", f"[{name}]"] + [f"{k} = {_toml(v)}" for k, v in table]
        if name == "study" and case.study.grid:
            lines += ["", "[study.grid]"] + [f"{json.dumps(k)} = {_toml(tuple(v))}"
                                             for k, v in case.study.grid]
    return "\n".join(lines).lstrip("\n") + "\n"


def _default(f):
    return f.default_factory() if f.default is MISSING else f.default
