"""The errors of what the user gives: a case file, a command-line argument.

Each is reported in one line and makes the command line exit with status 2.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["CaseError", "InputError"]


class InputError(ValueError):
    """An error in what the user gave (a case file, a command-line argument): one line."""


class CaseError(InputError):
    """A case file that does not follow the schema: one line, file, key and what was expected."""

    def __init__(self, path: str | Path, key: str, message: str):
        self.path, self.key, self.message = str(path), key, message
        where = f"{self.path}: {key}: " if key else f"{self.path}: "
        super().__init__(where + message)
