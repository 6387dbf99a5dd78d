"""Download the default data set from its public origins and verify every file's sha256.

The manifest (`hmimic/data/sources.json`) pins each file to a repository commit and a checksum
computed from the reference copy. A file is written only after its checksum matches (temporary
file, then rename); a mismatch raises IntegrityError and leaves nothing behind. `mirror` fetches
`{mirror}/{dest}` instead of the origin URL, for a copy laid out like the data directory.
"""

from __future__ import annotations

import hashlib
import json
import re
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from hmimic.errors import HmimicError, IntegrityError
from hmimic.io.artifacts import atomic_path, sha256_file


@dataclass(frozen=True)
class FetchOutcome:
    dest: str
    status: str  # "downloaded", "present" (already there, checksum ok)
    bytes: int


def load_manifest() -> list[dict[str, Any]]:
    raw = json.loads(resources.files("hmimic.data").joinpath("sources.json").read_text())
    return list(raw["files"])


def _download(url: str, timeout_s: float) -> bytes:
    try:
        with urllib.request.urlopen(url, timeout=timeout_s) as r:  # noqa: S310 (http/https only)
            return r.read()
    except (urllib.error.URLError, TimeoutError, OSError) as e:
        reason = getattr(e, "reason", e)
        raise HmimicError(f"download failed: {url} ({reason})") from None


def _lf_lines(source: bytes) -> list[str]:
    """The source's lines with CRLF and lone CR turned into LF; only LF ends a line (not the
    other breaks str.splitlines knows, such as \\x85 or \\x0c in latin-1 text)."""
    text = source.decode("latin-1").replace("\r\n", "\n").replace("\r", "\n")
    return re.findall(r"[^\n]*\n|[^\n]+$", text)


def derive_excerpt(source: bytes, spec: dict[str, Any]) -> bytes:
    """A BVH excerpt: the source's header, then every `step`-th row from the first row that
    starts with `first_row_prefix`, `count` rows, with new Frames and Frame Time lines. Line
    endings are normalised to LF first (mirrors of the CMU files use CRLF on most lines)."""
    lines = _lf_lines(source)
    i_frames = next(i for i, ln in enumerate(lines) if ln.startswith("Frames:"))
    i_time = i_frames + 1
    rows = lines[i_time + 1:]
    start = next((i for i, ln in enumerate(rows) if ln.startswith(spec["first_row_prefix"])), None)
    if start is None:
        raise IntegrityError(f"excerpt: no row starts with {spec['first_row_prefix']!r}")
    kept = rows[start::spec["step"]][: spec["count"]]
    header = lines[:i_frames] + [f"Frames: {len(kept)}\n", f"Frame Time: {spec['frame_time']}\n"]
    return "".join(header + kept).encode("latin-1")


def fetch_one(entry: dict[str, Any], dest_root: Path, mirror: str | None,
              timeout_s: float = 60.0) -> FetchOutcome:
    target = dest_root / entry["dest"]
    if target.is_file() and sha256_file(target) == entry["sha256"]:
        return FetchOutcome(entry["dest"], "present", target.stat().st_size)
    if mirror:
        data = _download(f"{mirror.rstrip('/')}/{entry['dest']}", timeout_s)
    else:
        data = _download(entry["url"], timeout_s)
        if "derive" in entry:
            data = derive_excerpt(data, entry["derive"])
    got = hashlib.sha256(data).hexdigest()
    if got != entry["sha256"]:
        raise IntegrityError(f"{entry['dest']}: sha256 {got[:16]}... does not match the recorded "
                             f"{entry['sha256'][:16]}...; refusing the file")
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)
    return FetchOutcome(entry["dest"], "downloaded", len(data))


def write_sources_md(dest_root: Path, entries: list[dict[str, Any]]) -> None:
    """A SOURCES.md per folder, with a licence column that `hmimic data list` reads."""
    by_dir: dict[Path, list[dict[str, Any]]] = {}
    for e in entries:
        by_dir.setdefault((dest_root / e["dest"]).parent, []).append(e)
    for folder, items in by_dir.items():
        lines = ["# Sources (written by `hmimic data fetch`)", "",
                 "| file | origin (repo @ commit : path) | licence |", "|---|---|---|"]
        lines += [f"| {Path(e['dest']).name} | {e['repo']} @ {e['commit']} : {e['path']} | "
                  f"{e['licence']} |" for e in items]
        with atomic_path(folder / "SOURCES.md") as tmp:
            tmp.write_text("\n".join(lines) + "\n")


def fetch_all(dest_root: Path, mirror: str | None = None,
              progress: Callable[[FetchOutcome], None] | None = None) -> list[FetchOutcome]:
    entries = load_manifest()
    out = []
    for e in entries:
        res = fetch_one(e, dest_root, mirror)
        out.append(res)
        if progress:
            progress(res)
    write_sources_md(dest_root, entries)
    return out
