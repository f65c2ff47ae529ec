"""numba's compile cache for the kernels of this package (``cache=True``).

numba writes its cache beside the source (``contact/__pycache__``), else under ``~/.cache``; a
user who can write neither (an installation owned by root, no home) would fail at the first
compile. :func:`use_writable_numba_cache` runs when ``contact`` is imported, before any
kernel is compiled.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from pathlib import Path

__all__ = ["use_writable_numba_cache"]

_SOURCE = Path(__file__).resolve().parent  # the package whose kernels use cache=True


def _private_dir(path: Path) -> bool:
    """``path`` exists or was made, is a directory of ours that only we may write."""
    try:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        info = path.lstat()
    except OSError:
        return False
    return (stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid()
            and not info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
            and os.access(path, os.W_OK | os.X_OK))


def use_writable_numba_cache() -> str | None:
    """Set NUMBA_CACHE_DIR unless it is set or numba can cache beside the source.

    numba's ``cache=True`` writes beside the source (``contact/__pycache__``), else under
    ``~/.cache``; a user who can write neither fails at import. The fallback is
    ``$XDG_CACHE_HOME/modalrub/numba`` (``~/.cache/...``), else a private directory in the
    temporary directory. Returns the directory chosen (None: nothing to do). It must run
    before the kernels are compiled; numba, if already imported, is told directly.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    cache = _SOURCE / "__pycache__"
    if os.access(cache if cache.exists() else _SOURCE, os.W_OK | os.X_OK):
        return None
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    for candidate in (Path(home) / "modalrub" / "numba",
                      Path(tempfile.gettempdir()) / f"modalrub-numba-{os.getuid()}"):
        if _private_dir(candidate):
            os.environ["NUMBA_CACHE_DIR"] = str(candidate)
            config = sys.modules.get("numba.core.config")
            if config is not None:
                config.CACHE_DIR = str(candidate)
            return str(candidate)
    return None


