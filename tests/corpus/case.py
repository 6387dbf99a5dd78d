"""One malformed input: how to build it (into a folder, from the valid inputs in `Base`), which
stages read it, and what the error must name."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from tests.corpus.base import Base

#: `Built.line` for "some line number" (a parser's position, not fixed by the case)
ANY_LINE = 0


@dataclass(frozen=True)
class Built:
    file: Path  # the malformed file: the error must name it
    arg: Path | None = None  # what the stage is given, where not `file` (spec YAML, index, run)
    line: int | None = None  # the 1-based line the error must name (ANY_LINE: some line)
    field: str | None = None  # a field / column / joint name the error must name
    extra: tuple[str, ...] = ()  # more CLI arguments


@dataclass(frozen=True)
class Case:
    id: str
    kind: str  # how a stage is given the file (tests/test_corpus.py: command)
    stages: tuple[str, ...]
    build: Callable[[Base, Path], Built] = field(repr=False)


def write(folder: Path, name: str, content: str | bytes) -> Path:
    p = folder / name
    p.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content)
    return p


def line_of(lines: list[str], needle: str, start: int = 0) -> int:
    """0-based index of the first line from `start` that contains `needle`."""
    return next(i for i in range(start, len(lines)) if needle in lines[i])


#: bytes that are not UTF-8 text, nor XML, JSON, YAML, Parquet or a pickle
GARBAGE = bytes((i * 37 + 11) % 256 for i in range(2048)).replace(b"PAR1", b"PAR0")
