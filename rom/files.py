"""File output and input of the stages: atomic writes, versioned npz files, content digests."""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
import zipfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

__all__ = ["DIGEST_LENGTH", "DamagedFileError", "atomic_path", "content_digest", "file_digest",
           "read_npz", "write_npz"]

DIGEST_LENGTH = 16  # hex characters of a content digest (64 bits)


class DamagedFileError(ValueError):
    """A stored file (results, modes, modal interface) that cannot be read: one line naming
    the file."""


def content_digest(*chunks: bytes) -> str:
    """SHA-256 of the chunks, one after the other, as :data:`DIGEST_LENGTH` hex characters."""
    h = hashlib.sha256()
    for chunk in chunks:
        h.update(chunk)
    return h.hexdigest()[:DIGEST_LENGTH]


def file_digest(path: str | Path) -> str:
    """:func:`content_digest` of a file's bytes, read in blocks."""
    with open(path, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()[:DIGEST_LENGTH]


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it to ``path`` when the block completes.

    On any error (or interruption) the temporary file is removed and ``path``, if it existed,
    is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    tmp = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the final file the usual mode
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_npz(path: str | Path, arrays: dict, *, version: int, info: dict) -> None:
    """Write ``arrays`` atomically with a ``format_version`` and provenance strings ``info``."""
    data = {"format_version": np.array(version), **arrays,
            "info_keys": np.array(list(info), dtype=str),
            "info_values": np.array([str(v) for v in info.values()], dtype=str)}
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **data)


@contextlib.contextmanager
def read_npz(path: str | Path, *, version: int, what: str) -> Iterator[tuple[dict, dict]]:
    """Open a file written by :func:`write_npz`; yield its arrays and its ``info``.

    Every problem, in the file or in what the block builds from it (a validation error),
    becomes one :class:`DamagedFileError` that names the file.
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:  # numpy would read anything else as a pickle, refused
            # in words that change with its version
            if f.read(4) != b"PK\x03\x04":
                raise DamagedFileError(f"{path}: not a readable {what} file (not an .npz "
                                       "archive)")
        with np.load(path, allow_pickle=False) as z:
            found = int(z["format_version"])
            if found != version:
                raise DamagedFileError(f"format_version {found}, expected {version}")
            info = dict(zip(z["info_keys"].tolist(), z["info_values"].tolist(), strict=True))
            yield z, info
    except (KeyError, OSError, EOFError, zipfile.BadZipFile) as err:
        raise DamagedFileError(f"{path}: not a readable {what} file ({err})") from None
    except ValueError as err:  # numpy's refusal of a non-npz file lands here too
        message = str(err) if str(err).startswith(str(path)) else f"{path}: {err}"
        raise DamagedFileError(message) from None
