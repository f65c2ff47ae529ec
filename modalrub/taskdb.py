"""The driver's task database: doit's SQLite backend (``out/.doit.sqlite``, modalrub.driver).

Its records name the files relative to the case directory, so that a copied or moved case
keeps them (``_RelativeDB``). :class:`TaskDB`, the backend of a run, commits at every write,
so that a run killed after a stage succeeded keeps that stage up to date, and notes where it
could not write (a full disk) for the run to say in one line; :class:`ReadOnlyDB` is the
database opened for ``status`` alone; :func:`damaged_db` says why a database cannot be
trusted (the driver then rebuilds it).
"""

from __future__ import annotations

import contextlib
import json
import os
import sqlite3
from pathlib import Path

from doit.dependency import SqliteDB

__all__ = ["ReadOnlyDB", "TaskDB", "damaged_db"]


class _RelativeDB(SqliteDB):
    """doit's SQLite task database with the files keyed relative to the case directory (the
    database's grandparent), so that a copied or moved case keeps its records."""

    def __init__(self, name, codec, *, module_name=None):
        self._case_dir = Path(name).resolve().parent.parent
        super().__init__(name, codec, module_name=module_name)

    def _key(self, dep):
        if isinstance(dep, str) and os.path.isabs(dep):
            with contextlib.suppress(ValueError):
                return "case:" + Path(dep).relative_to(self._case_dir).as_posix()
        return dep

    def _path(self, key):
        if isinstance(key, str) and key.startswith("case:"):
            return str(self._case_dir / key[len("case:"):])
        return key

    def get(self, task_id, dependency):
        value = super().get(task_id, self._key(dependency))
        if dependency == "deps:" and isinstance(value, list | tuple):
            value = tuple(self._path(d) for d in value)
        return value

    def set(self, task_id, dependency, value):
        if dependency == "deps:":
            value = tuple(self._key(d) for d in value)
        super().set(task_id, self._key(dependency), value)


class TaskDB(_RelativeDB):
    """The task database of a run, committed at every write (doit's own commits once, at
    the end of a run): a run killed after a stage succeeded keeps that stage up to date.
    Entries are written in the order doit saves them, the input states after the stage's
    own values, so a run killed in between leaves the stage stale, never falsely current."""

    # the database path -> why it could not be written (a full disk), for the run to say in
    # one line (doit prints a traceback for an error of its backend)
    unsaved: dict[str, str] = {}

    def set(self, task_id, dependency, value):
        super().set(task_id, dependency, value)
        try:
            self._conn.execute("insert or replace into doit values (?,?)",
                               (task_id, self.codec.encode(self._cache[task_id])))
            self._conn.commit()
        except (sqlite3.Error, OSError) as err:  # not recorded: the stage reruns next time
            self._unsaved(err)

    def remove(self, task_id):
        try:
            super().remove(task_id)
        except (sqlite3.Error, OSError) as err:
            self._unsaved(err)

    def dump(self):
        try:
            super().dump()
        except (sqlite3.Error, OSError) as err:
            self._unsaved(err)
            with contextlib.suppress(sqlite3.Error):
                self._conn.close()

    def _unsaved(self, err) -> None:
        self.unsaved.setdefault(str(Path(self.name).resolve()), str(err))


class ReadOnlyDB(_RelativeDB):
    """The task database opened read-only (``status`` of a case nobody may write)."""

    def _sqlite3(self, name):
        conn = sqlite3.connect(f"{Path(name).resolve().as_uri()}?mode=ro", uri=True)

        def row(cursor, values):
            return {c[0]: v for c, v in zip(cursor.description, values, strict=True)}

        conn.row_factory = row
        return conn

    def _get_task_data(self, task_id):
        data = self._conn.execute("select task_data from doit where task_id=?",
                                  (task_id,)).fetchone()
        return self.codec.decode(data["task_data"]) if data else {}

    def dump(self):
        self._conn.close()


def damaged_db(path: Path) -> str | None:
    """Why the task database at ``path`` cannot be trusted, or None (also when absent)."""
    if not path.exists():
        return None
    try:
        conn = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
        try:
            rows = conn.execute("select task_id, task_data from doit").fetchall()
        finally:
            conn.close()
        for task_id, data in rows:
            record = json.loads(data)
            if not isinstance(task_id, str) or not isinstance(record, dict) or \
                    not isinstance(record.get("_values_:", {}), dict):
                return f"a malformed record for {task_id!r}"
    except (sqlite3.Error, json.JSONDecodeError, TypeError, UnicodeDecodeError) as err:
        return str(err)
    return None
