"""Artifact metadata, checksums and atomic writes.

Every artifact carries `schema` {name, version} and `meta` {hmimic_version, git_commit, created,
config (resolved), inputs {role: {path, sha256}}}. Files are written to a temporary file in the
target folder and renamed into place, so a failure never leaves a partial artifact behind.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import subprocess
import tempfile
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from hmimic import __version__
from hmimic.errors import HmimicError, InputFileError

#: OS errors of the disk or the folder (not bugs): a one-line error naming the file.
DISK_ERRORS = {errno.EROFS, errno.ENOSPC, errno.EACCES, errno.EPERM, errno.EDQUOT}


class OutputError(HmimicError):
    """An output could not be written (read-only or full disk, no permission)."""

    def __init__(self, path: str | Path, err: OSError) -> None:
        self.path, self.err = str(path), err
        super().__init__(f"{path}: cannot write ({err.strerror or err}); nothing was left there")

    def __reduce__(self):
        return (type(self), (self.path, self.err))

#: Current version of each artifact schema written by this hmimic.
SCHEMAS: dict[str, int] = {"hmimic.binding": 2}  # the version written
#: versions read (v2 added the robot's spec record and the BVH up axis; v1 files still bind)
READABLE: dict[str, tuple[int, ...]] = {"hmimic.binding": (1, 2)}


def sha256_file(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def git_commit() -> str | None:
    """The commit of the hmimic source tree (suffix '-dirty' with local changes), or None."""
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", "hmimic"],
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return out + ("-dirty" if dirty else "")


def make_meta(config: dict[str, Any], inputs: dict[str, str | Path]) -> dict[str, Any]:
    """Metadata block; `created` is the only field that varies between identical runs."""
    return {
        "hmimic_version": __version__,
        "git_commit": git_commit(),
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "config": config,
        "inputs": {k: {"path": portable_path(p), "sha256": sha256_file(p)}
                   for k, p in inputs.items()},
    }


def portable_path(path: str | Path) -> str:
    """A path as an artifact records it: relative to the working directory (no absolute
    machine paths in artifacts; the sha256 beside it identifies the file)."""
    p = Path(path)
    return os.path.relpath(p) if p.is_absolute() else str(p)


@contextlib.contextmanager
def atomic_path(path: str | Path, keep_suffix: bool = False) -> Iterator[Path]:
    """Yield a temporary path next to `path`; rename it onto `path` only if the block succeeds.

    keep_suffix: the temporary name ends like the target (for writers that go by extension)."""
    target = Path(path)
    suffix = f".tmp{target.suffix}" if keep_suffix else ".tmp"
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=target.parent)
    except OSError as e:
        if e.errno not in DISK_ERRORS:
            raise
        raise OutputError(target, e) from None
    os.close(fd)
    tmp_path = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp makes 0600; give the usual permissions
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except OSError as e:
        if e.errno not in DISK_ERRORS:
            raise
        raise OutputError(target, e) from None
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_json(path: str | Path, obj: Any) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=2, sort_keys=False) + "\n")


def read_json_artifact(path: str | Path, schema: str) -> dict[str, Any]:
    """Read a JSON artifact and check its schema name and version."""
    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, "file not found")
    try:
        obj = json.loads(p.read_text())
    except json.JSONDecodeError as e:
        raise InputFileError(p, f"not valid JSON ({e.msg})", e.lineno) from None
    got = obj.get("schema", {}) if isinstance(obj, dict) else {}
    if got.get("name") != schema:
        raise InputFileError(p, f"expected a {schema} artifact, got schema {got.get('name')!r}")
    if got.get("version") not in READABLE[schema]:
        raise InputFileError(p, f"{schema} version {got.get('version')} is not supported by this "
                             f"hmimic (reads version {SCHEMAS[schema]}); re-run the stage")
    return obj
