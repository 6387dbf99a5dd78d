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

import yaml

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


#: the numerical packages whose versions an artifact records (outputs can move between versions)
RECORDED_PACKAGES = ("numpy", "scipy", "casadi", "pin", "mujoco", "torch", "pot", "onnxruntime")


def package_versions() -> dict[str, str | None]:
    """Python's and each RECORDED_PACKAGES' installed version (None where not installed)."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    out: dict[str, str | None] = {"python": platform.python_version(),
                                  "machine": platform.machine()}
    for name in RECORDED_PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out


def make_meta(config: dict[str, Any], inputs: dict[str, str | Path]) -> dict[str, Any]:
    """Metadata block; `created` is the only field that varies between identical runs on one
    machine (`packages` records the numerical libraries that made it)."""
    return {
        "hmimic_version": __version__,
        "git_commit": git_commit(),
        "packages": package_versions(),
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


def read_text_file(path: str | Path, what: str = "file") -> str:
    """A UTF-8 text file (a byte-order mark is dropped); binary or missing files are an
    InputFileError naming the file."""
    p = Path(path)
    if p.is_dir():
        raise InputFileError(p, f"is a directory, not a {what}")
    if not p.is_file():
        raise InputFileError(p, f"{what} not found")
    try:
        return p.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputFileError(p, f"not a text file ({e.reason} at byte {e.start})") from None


def read_json_file(path: str | Path, what: str = "JSON file") -> Any:
    """Parsed JSON; a syntax error names the file and the line."""
    text = read_text_file(path, what)
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        hint = "; it looks like YAML" if _looks_like_yaml(text) else ""
        raise InputFileError(path, f"not valid JSON ({e.msg}){hint}", e.lineno) from None


def _looks_like_yaml(text: str) -> bool:
    try:
        return isinstance(yaml.safe_load(text), dict)
    except yaml.YAMLError:
        return False


def yaml_problem(e: yaml.YAMLError) -> tuple[str, int | None]:
    """A YAML error as one line of text and its 1-based line number (when known)."""
    mark = getattr(e, "problem_mark", None) or getattr(e, "context_mark", None)
    problem = getattr(e, "problem", None) or getattr(e, "context", None) or str(e)
    return " ".join(str(problem).split()), (mark.line + 1 if mark is not None else None)


def read_yaml_file(path: str | Path, what: str = "YAML file") -> Any:
    """Parsed YAML; a syntax error names the file and the line, on one line."""
    text = read_text_file(path, what)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        problem, line = yaml_problem(e)
        raise InputFileError(path, f"invalid YAML ({problem})", line) from None


def read_json_artifact(path: str | Path, schema: str) -> dict[str, Any]:
    """Read a JSON artifact and check its schema name and version."""
    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, "file not found")
    obj = read_json_file(p, f"{schema} artifact")
    got = obj.get("schema", {}) if isinstance(obj, dict) else {}
    if not isinstance(got, dict):
        got = {"name": got}
    if got.get("name") != schema:
        raise InputFileError(p, f"expected a {schema} artifact, got schema {got.get('name')!r}")
    if got.get("version") not in READABLE[schema]:
        raise InputFileError(p, f"{schema} version {got.get('version')} is not supported by this "
                             f"hmimic (reads version {SCHEMAS[schema]}); re-run the stage")
    return obj
