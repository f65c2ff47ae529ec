"""What produced a result: the package version, the source commit, the host, the time (UTC).

``out/summary.json`` and the report carry it, so that a result can be traced to the code that
computed it.
"""

from __future__ import annotations

import datetime
import functools
import platform
import subprocess
from importlib import metadata
from pathlib import Path

__all__ = ["now", "source"]

_ROOT = Path(__file__).resolve().parents[1]


def now() -> str:
    """The current UTC time, ISO 8601 to the second."""
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")


@functools.cache
def source() -> dict:
    """{"version": the installed package's, "commit": the source tree's git commit (with
    "+modified" when the tree has uncommitted changes), or None outside a git checkout,
    "host": the machine's network name}."""
    try:
        version = metadata.version("modalrub")
    except metadata.PackageNotFoundError:
        version = None
    commit = None
    try:
        run = functools.partial(subprocess.run, cwd=_ROOT, capture_output=True, text=True,
                                timeout=10)
        head = run(["git", "rev-parse", "--short=12", "HEAD"])
        if head.returncode == 0:
            commit = head.stdout.strip()
            dirty = run(["git", "status", "--porcelain", "--untracked-files=no"])
            if dirty.returncode == 0 and dirty.stdout.strip():
                commit += "+modified"
    except (OSError, subprocess.SubprocessError):
        pass
    return {"version": version, "commit": commit, "host": platform.node() or None}
