"""BVH reader: hierarchy (joints, offsets, channel orders, End Sites) and motion.

A small hand-written parser (docs/architecture.md says why not a PyPI package): it keeps
line numbers for every error, accepts any rotation order, 3- and 6-channel (any 1-6) joints and
leaf joints without an End Site, and parses the MOTION block in one vectorised numpy call.

Values are returned exactly as in the file (file units, file axes, degrees); conversion to the
project's Z-up metric world is `hmimic.skeleton.tree.skeleton_from_bvh`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hmimic.errors import InputFileError
from hmimic.skeleton.bvh_data import BvhClip, BvhJoint

__all__ = ["BvhClip", "BvhJoint", "read_bvh"]

VALID_CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")


class _Lines:
    """Line cursor over the hierarchy that skips blank lines and reports 1-based numbers."""

    def __init__(self, path: str, lines: list[str]):
        self.path, self.lines, self.pos = path, lines, 0

    def next(self, expect: str) -> tuple[list[str], int]:
        while self.pos < len(self.lines):
            self.pos += 1
            toks = self.lines[self.pos - 1].split()
            if toks:
                return toks, self.pos
        raise InputFileError(self.path, f"unexpected end of file, expected {expect}",
                             self.pos or None)

    def error(self, message: str, line: int) -> InputFileError:
        return InputFileError(self.path, message, line)


def _parse_offset(cur: _Lines) -> tuple[float, float, float]:
    toks, ln = cur.next("OFFSET")
    if toks[0] != "OFFSET" or len(toks) != 4:
        raise cur.error(f"expected 'OFFSET x y z', got {' '.join(toks)!r}", ln)
    try:
        vals = tuple(float(t) for t in toks[1:])
    except ValueError:
        raise cur.error(f"non-numeric OFFSET {' '.join(toks[1:])!r}", ln) from None
    if not all(np.isfinite(vals)):
        raise cur.error("OFFSET is not finite", ln)
    return vals  # type: ignore[return-value]


def _parse_channels(cur: _Lines) -> tuple[tuple[str, ...], int]:
    toks, ln = cur.next("CHANNELS")
    if toks[0] != "CHANNELS" or len(toks) < 2:
        raise cur.error(f"expected 'CHANNELS n ...', got {' '.join(toks)!r}", ln)
    try:
        n = int(toks[1])
    except ValueError:
        raise cur.error(f"channel count {toks[1]!r} is not an integer", ln) from None
    names = tuple(toks[2:])
    if n != len(names):
        raise cur.error(f"CHANNELS declares {n} channels but lists {len(names)}", ln)
    if not 1 <= n <= 6:
        raise cur.error(f"a joint must have 1 to 6 channels, got {n}", ln)
    for c in names:
        if c not in VALID_CHANNELS:
            raise cur.error(f"unknown channel {c!r}; valid: {', '.join(VALID_CHANNELS)}", ln)
    if len(set(names)) != n:
        raise cur.error("a channel is listed twice", ln)
    return names, ln


def _parse_hierarchy(cur: _Lines) -> list[BvhJoint]:
    joints: list[BvhJoint] = []
    toks, ln = cur.next("HIERARCHY")
    if toks != ["HIERARCHY"]:
        raise cur.error("file does not start with HIERARCHY", ln)
    toks, ln = cur.next("ROOT")
    if toks[0] != "ROOT" or len(toks) != 2:
        raise cur.error("expected 'ROOT name'", ln)
    ncols = _parse_joint(cur, joints, toks[1], -1, ln, 0, is_end=False)
    if ncols == 0:
        raise cur.error("the skeleton has no channels", ln)
    return joints


def _parse_joint(cur: _Lines, joints: list[BvhJoint], name: str, parent: int, line: int,
                 col: int, is_end: bool) -> int:
    """Parse one joint block (after its keyword line); returns the next free motion column."""
    toks, ln = cur.next("{")
    if toks != ["{"]:
        raise cur.error(f"expected '{{' after {name!r}", ln)
    offset = _parse_offset(cur)
    channels: tuple[str, ...] = ()
    if not is_end:
        channels, _ = _parse_channels(cur)
    me = len(joints)
    joints.append(BvhJoint(name, parent, offset, channels, col, line, is_end))
    col += len(channels)
    while True:
        toks, ln = cur.next("'}' closing " + repr(name))
        if toks == ["}"]:
            return col
        if is_end:
            raise cur.error("an End Site cannot have children", ln)
        if toks[0] == "JOINT" and len(toks) == 2:
            col = _parse_joint(cur, joints, toks[1], me, ln, col, is_end=False)
        elif toks[:2] == ["End", "Site"]:
            col = _parse_joint(cur, joints, f"{name}_End", me, ln, col, is_end=True)
        else:
            raise cur.error(f"expected JOINT, End Site or '}}', got {' '.join(toks)!r}", ln)


def _header_value(cur: _Lines, key: str) -> tuple[str, int]:
    toks, ln = cur.next(key)
    line = " ".join(toks)
    if not line.startswith(key):
        raise cur.error(f"expected '{key}', got {line!r}", ln)
    return line[len(key):].strip(), ln


def _parse_motion(cur: _Lines, ncols: int) -> tuple[float, NDArray[np.float64]]:
    toks, ln = cur.next("MOTION")
    if toks != ["MOTION"]:
        raise cur.error(f"expected MOTION, got {' '.join(toks)!r}", ln)
    val, ln = _header_value(cur, "Frames:")
    try:
        nframes = int(val)
    except ValueError:
        raise cur.error(f"Frames: {val!r} is not an integer", ln) from None
    val, ln_ft = _header_value(cur, "Frame Time:")
    try:
        frame_time = float(val)
    except ValueError:
        raise cur.error(f"Frame Time: {val!r} is not a number", ln_ft) from None
    if not (np.isfinite(frame_time) and frame_time > 0):
        raise cur.error(f"Frame Time must be positive, got {val}", ln_ft)
    first = cur.pos
    rows = [(i + first + 1, s) for i, s in enumerate(cur.lines[first:]) if s.strip()]
    if nframes <= 0 or not rows:
        raise cur.error("empty MOTION section (no frames)", ln if nframes <= 0 else ln_ft)
    return frame_time, _rows_to_array(cur, rows, nframes, ncols, ln)


def _rows_to_array(cur: _Lines, rows: list[tuple[int, str]], nframes: int, ncols: int,
                   frames_line: int) -> NDArray[np.float64]:
    if len(rows) != nframes:
        raise cur.error(f"Frames: says {nframes} but the file has {len(rows)} rows", frames_line)
    for ln, s in rows:
        if len(s.split()) != ncols:
            raise cur.error(f"row has {len(s.split())} values, the hierarchy declares {ncols}", ln)
    try:
        data = np.array(" ".join(s for _, s in rows).split(), dtype=np.float64)
    except ValueError:
        for ln, s in rows:
            try:
                np.array(s.split(), dtype=np.float64)
            except ValueError as e:
                raise cur.error(f"non-numeric value ({e})", ln) from None
        raise
    data = data.reshape(nframes, ncols)
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise cur.error(f"non-finite value (NaN or inf) in column {c + 1}", rows[r][0])
    return data


def parse_bvh_text(text: str, path: str = "<string>") -> BvhClip:
    """Parse BVH text (a UTF-8 byte-order mark and CRLF line ends are fine); raises
    InputFileError naming `path` and the line."""
    cur = _Lines(path, text.removeprefix("\ufeff").splitlines())
    joints = _parse_hierarchy(cur)
    ncols = sum(len(j.channels) for j in joints)
    names = [j.name for j in joints]
    again = next((j for i, j in enumerate(joints) if names.index(j.name) != i), None)
    if again is not None:  # the second use of the name
        first = joints[names.index(again.name)].line
        raise cur.error(f"joint name {again.name!r} is used twice (first on line {first})",
                        again.line)
    frame_time, motion = _parse_motion(cur, ncols)
    return BvhClip(path=path, joints=tuple(joints), frame_time_s=frame_time, motion=motion)


def read_bvh(path: str | Path) -> BvhClip:
    """Read and parse a BVH file."""
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8-sig", errors="strict")
    except FileNotFoundError:
        raise InputFileError(p, "file not found") from None
    except UnicodeDecodeError as e:
        raise InputFileError(p, f"not a text file ({e.reason} at byte {e.start})") from None
    except IsADirectoryError:
        raise InputFileError(p, "is a directory, not a BVH file") from None
    return parse_bvh_text(text, str(p))
