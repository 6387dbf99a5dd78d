"""Malformed BVH files (read by bind and retarget), derived from the real walk clip."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from tests.corpus.base import Base
from tests.corpus.case import GARBAGE, Built, Case, line_of, write

STAGES = ("bind", "retarget")
Edit = Callable[[list[str]], int | None]  # edits the lines in place, returns the 1-based line


def _lines(base: Base) -> list[str]:
    return base.walk.read_text().splitlines()


def _rows(lines: list[str]) -> int:
    """0-based index of the first motion row."""
    return line_of(lines, "Frame Time:") + 1


def _set_value(lines: list[str], row: int, col: int, value: str) -> int:
    i = _rows(lines) + row
    vals = lines[i].split()
    vals[col] = value
    lines[i] = " ".join(vals)
    return i + 1


def _replace(lines: list[str], needle: str, old: str, new: str) -> int:
    i = line_of(lines, needle)
    lines[i] = lines[i].replace(old, new, 1)
    return i + 1


def _drop_value(lines: list[str]) -> int:
    i = _rows(lines) + 120
    lines[i] = " ".join(lines[i].split()[:-1])
    return i + 1


def _zero_bone(lines: list[str]) -> int:
    """The LeftLeg joint (the knee of the l_hip -> l_knee bone) on top of LeftUpLeg."""
    j = line_of(lines, "JOINT LeftLeg")
    k = line_of(lines, "OFFSET", j)
    lines[k] = lines[k][: lines[k].index("OFFSET")] + "OFFSET 0 0 0"
    return j + 1


def _duplicate(lines: list[str]) -> int:
    return _replace(lines, "JOINT LeftLeg", "LeftLeg", "LeftUpLeg")


def _truncate_motion(lines: list[str]) -> int:
    frames = line_of(lines, "Frames:")
    cut = _rows(lines) + 100
    lines[cut] = lines[cut][: len(lines[cut]) // 2]
    del lines[cut + 1:]
    return frames + 1


def _edited(edit: Edit) -> Callable[[Base, Path], Built]:
    def build(base: Base, folder: Path) -> Built:
        lines = _lines(base)
        line = edit(lines)
        return Built(write(folder, "clip.bvh", "\n".join(lines) + "\n"), line=line)
    return build


def _cut(keep: Callable[[list[str]], int]) -> Callable[[Base, Path], Built]:
    def build(base: Base, folder: Path) -> Built:
        lines = _lines(base)
        n = keep(lines)
        return Built(write(folder, "clip.bvh", "\n".join(lines[:n]) + "\n"), line=n)
    return build


def _raw(content: str | bytes, line: int | None) -> Callable[[Base, Path], Built]:
    return lambda base, folder: Built(write(folder, "clip.bvh", content), line=line)


EDITS: dict[str, Edit] = {
    "bvh_truncated_motion": _truncate_motion,
    "bvh_row_value_count": _drop_value,
    "bvh_nan": lambda L: _set_value(L, 200, 4, "nan"),
    "bvh_inf": lambda L: _set_value(L, 250, 7, "-inf"),
    "bvh_non_numeric": lambda L: _set_value(L, 30, 12, "1.2.3"),
    "bvh_huge_frames": lambda L: _replace(L, "Frames:", "344", "2000000000"),
    "bvh_frames_not_integer": lambda L: _replace(L, "Frames:", "344", "many"),
    "bvh_frame_time_zero": lambda L: _replace(L, "Frame Time:", ".0083333", "0"),
    "bvh_frame_time_negative": lambda L: _replace(L, "Frame Time:", ".0083333", "-.0083333"),
    "bvh_unknown_channel": lambda L: _replace(L, "CHANNELS 3", "Yrotation", "Wrotation"),
    "bvh_channel_count": lambda L: _replace(L, "CHANNELS 6", "CHANNELS 6", "CHANNELS 7"),
    "bvh_non_numeric_offset": lambda L: _replace(L, "OFFSET 1.65674", "1.65674", "1,65674"),
    "bvh_duplicate_joint": _duplicate,
    "bvh_zero_length_bone": _zero_bone,
}


def cases() -> list[Case]:
    out = [Case(k, "bvh", STAGES, _edited(e)) for k, e in EDITS.items()]
    out += [
        Case("bvh_truncated_hierarchy", "bvh", STAGES, _cut(lambda L: 40)),
        Case("bvh_missing_motion", "bvh", STAGES, _cut(lambda L: line_of(L, "MOTION"))),
        Case("bvh_empty", "bvh", STAGES, _raw("", None)),
        Case("bvh_binary_garbage", "bvh", STAGES, _raw(GARBAGE, None)),
        Case("bvh_no_root", "bvh", STAGES, _raw("HIERARCHY\nJOINT Hips\n{\n}\n", 2)),
    ]
    return out
