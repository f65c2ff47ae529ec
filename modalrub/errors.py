"""How modalrub reports errors: the errors of what the user gives, and the one line of a bug.

An :class:`InputError` (a :class:`CaseError` for a case file) is an error in a case file or a
command-line argument: one line naming the file or the argument and the key, exit status 2.
Any error that is neither that nor a fault of the environment or of a stored file
(``modalrub.driver.FAULTS``) is a bug: one line by :func:`internal_error`, exit status 1, the
traceback only when ``MODALRUB_TRACEBACK`` is set.
"""

from __future__ import annotations

import contextlib
import os
import traceback
from pathlib import Path

__all__ = ["TRACEBACK_VARIABLE", "CaseError", "InputError", "internal_error", "wants_traceback",
           "where"]

_ROOT = Path(__file__).resolve().parent.parent
TRACEBACK_VARIABLE = "MODALRUB_TRACEBACK"  # set (non-empty): a bug raises with its traceback


class InputError(ValueError):
    """An error in what the user gave (a case file, a command-line argument): one line."""


class CaseError(InputError):
    """A case file that does not follow the schema: one line, file, key and what was expected."""

    def __init__(self, path: str | Path, key: str, message: str):
        self.path, self.key, self.message = str(path), key, message
        where = f"{self.path}: {key}: " if key else f"{self.path}: "
        super().__init__(where + message)


def where(err: BaseException) -> str:
    """file:line of the innermost frame of a traceback, relative to the source tree."""
    frame = traceback.extract_tb(err.__traceback__)[-1]
    path = Path(frame.filename)
    with contextlib.suppress(ValueError):
        path = path.relative_to(_ROOT)
    return f"{path}:{frame.lineno}"


def internal_error(err: BaseException) -> str:
    """The one line of an unexpected error: its type, message and where it was raised."""
    return (f"internal error: {type(err).__name__}: {err} (at {where(err)}; set "
            f"{TRACEBACK_VARIABLE}=1 for the traceback)")


def wants_traceback() -> bool:
    """Whether a bug is to raise with its traceback rather than print its line."""
    return bool(os.environ.get(TRACEBACK_VARIABLE))
