"""Exception hierarchy.

Every error a user can cause (bad files, bad names, bad config) is an `HmimicError`. The CLI
prints its one-line message and exits with code 2; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path


class HmimicError(Exception):
    """Base class for errors caused by user input."""


class InputFileError(HmimicError):
    """A malformed input file; the message names the file and, where known, the line."""

    def __init__(self, path: str | Path, message: str, line: int | None = None) -> None:
        self.path = str(path)
        self.line = line
        self.message = message
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")

    def __reduce__(self):  # picklable: raised in a worker process, re-raised in the parent
        return (type(self), (self.path, self.message, self.line))


class UnknownNameError(HmimicError):
    """A joint, frame or key that does not exist; the message lists the valid names."""

    def __init__(self, kind: str, name: str, valid: list[str] | tuple[str, ...], where: str = ""):
        self.kind = kind
        self.name = name
        self.valid = list(valid)
        self.where = where
        shown = ", ".join(self.valid[:80]) + (" ..." if len(self.valid) > 80 else "")
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}unknown {kind} {name!r}; valid names: {shown}")

    def __reduce__(self):
        return (type(self), (self.kind, self.name, self.valid, self.where))


class ConfigError(HmimicError):
    """An invalid configuration value; the message names the field."""


class DataNotFoundError(HmimicError):
    """The data directory or a file inside it is missing."""


class IntegrityError(HmimicError):
    """A downloaded or stored file does not match its recorded checksum."""


def check_known(kind: str, names: str | Iterable[str], valid: Iterable[str],
                also: str = "") -> None:
    """A config validator's check of registry names: ValueError naming the first unknown one
    and the valid ones (`also`: a further accepted word, e.g. "all")."""
    table = list(valid)
    given = [names] if isinstance(names, str) else list(names)
    bad = [n for n in given if n not in table]
    if bad:
        raise ValueError(f"unknown {kind} {bad[0]!r}; valid: {', '.join(table)}"
                         + (f", {also}" if also else ""))
