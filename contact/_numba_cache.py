"""numba's compile cache for the kernels of this package (``cache=True``).

Two things numba's own cache does not do, and this module does when ``contact`` is imported,
before any kernel is compiled:

- **invalidate on a callee's change.** numba keys a cached function by its own source file's
  time stamp: when ``kernel.integrate`` is cached and ``fields.py`` or ``laws.py`` change, the
  stale machine code of ``integrate`` (which inlined the old callees) is loaded and runs
  silently. The cache directory is therefore keyed by a digest of every source of this
  package: any change to any of them compiles afresh.
- **a writable place.** numba writes beside the source (``contact/__pycache__``), else under
  ``~/.cache``; a user who can write neither (an installation owned by root, no home) would fail
  at the first compile. The fallback is ``$XDG_CACHE_HOME/modalrub/numba`` (``~/.cache/...``),
  else a private directory in the temporary directory.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import sys
import tempfile
from pathlib import Path

__all__ = ["use_writable_numba_cache", "source_digest"]

_SOURCE = Path(__file__).resolve().parent  # the package whose kernels use cache=True
_PREFIX = "modalrub-"


def source_digest() -> str:
    """A digest of every Python source of this package (names and contents)."""
    h = hashlib.sha256()
    for path in sorted(_SOURCE.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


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


def _writable(path: Path) -> bool:
    """``path`` is, or can be made as, a writable directory."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(path, os.W_OK | os.X_OK)


def _prune(base: Path, keep: str) -> None:
    """Remove the caches of other source versions under a base of ours (best effort)."""
    try:
        for old in base.iterdir():
            if old.name.startswith(_PREFIX) and old.name != keep and old.is_dir():
                shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass


def use_writable_numba_cache() -> str:
    """Point numba's cache at a writable directory keyed by :func:`source_digest`.

    The base is the user's NUMBA_CACHE_DIR if set, else ``contact/__pycache__/numba`` if
    writable, else the fallbacks of the module's docstring; the directory is
    ``<base>/modalrub-<digest>``. It is exported in NUMBA_CACHE_DIR, so processes started from
    this one (workers) use the same; an environment that already names this version's
    directory is kept, one that names another version's is replaced by its sibling. Only the
    in-tree base is pruned of other versions (the fallbacks are shared by every installation
    of the user). Returns the directory chosen.
    """
    name = _PREFIX + source_digest()
    given = os.environ.get("NUMBA_CACHE_DIR")
    if given and Path(given).name == name:
        return given
    if given and Path(given).name.startswith(_PREFIX):  # a parent of other sources set it
        given = str(Path(given).parent)
    if given:
        base, ours = Path(given), False
    else:
        home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                ".cache")
        base, ours = None, True
        if _writable(_SOURCE / "__pycache__" / "numba"):
            base = _SOURCE / "__pycache__" / "numba"
        else:  # shared by every installation of this user: not pruned
            ours = False
            for candidate in (Path(home) / "modalrub" / "numba",
                              Path(tempfile.gettempdir()) / f"modalrub-numba-{os.getuid()}"):
                if _private_dir(candidate):
                    base = candidate
                    break
        if base is None:  # nowhere to write: numba compiles without caching
            base = Path(tempfile.mkdtemp(prefix="modalrub-numba-"))
    chosen = base / name
    if ours:
        _prune(base, name)
    os.environ["NUMBA_CACHE_DIR"] = str(chosen)
    config = sys.modules.get("numba.core.config")
    if config is not None:
        config.CACHE_DIR = str(chosen)
    return str(chosen)
