"""One writer per output folder: a lock file naming the process that holds it (a stale lock
of a process that is gone is taken over), and cleanup of the temporary files a killed process
left behind (`atomic_path` names them `.<target>.<random>.tmp[.<suffix>]`)."""

from __future__ import annotations

import contextlib
import json
import os
import re
import socket
import sys
import time
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from hmimic.errors import HmimicError

LOCK_NAME = ".hmimic.lock"
_TEMP = re.compile(r"^\..+\.[A-Za-z0-9_]{8}\.tmp(\.\w+)?$")


def _holder(lock: Path) -> dict[str, Any] | None:
    try:
        return json.loads(lock.read_text())
    except (OSError, ValueError):
        return None


def _alive(holder: dict[str, Any] | None, lock: Path) -> bool:
    """Whether the lock's process may still run (unknown hosts and fresh unreadable locks
    count as alive)."""
    if holder is None:  # being written right now, or garbage from long ago
        with contextlib.suppress(OSError):
            return time.time() - lock.stat().st_mtime < 30.0
        return False
    if holder.get("host") != socket.gethostname():
        return True
    try:
        os.kill(int(holder["pid"]), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, KeyError, ValueError, TypeError):
        return True
    return True


def _take(lock: Path, command: str) -> None:
    info = {"pid": os.getpid(), "host": socket.gethostname(), "command": command,
            "started": datetime.now(UTC).isoformat(timespec="seconds")}
    for _ in range(3):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            holder = _holder(lock)
            if _alive(holder, lock):
                who = (f"pid {holder.get('pid')} on {holder.get('host')}, since "
                       f"{holder.get('started')}: {holder.get('command')}") if holder else "?"
                msg = (f"{lock.parent}: another hmimic is writing here ({who}); wait for it, or "
                       f"delete {lock} if that process is gone")
                raise HmimicError(msg) from None
            with contextlib.suppress(FileNotFoundError):
                lock.unlink()  # stale: its process is gone
            continue
        with os.fdopen(fd, "w") as f:
            json.dump(info, f)
        return
    raise HmimicError(f"{lock.parent}: could not take the lock {lock}")


def clean_temporaries(folder: Path) -> list[Path]:
    """Remove the temporary files of interrupted writes in `folder` and its subfolders."""
    gone = []
    for p in folder.rglob(".*.tmp*"):
        if p.is_file() and _TEMP.match(p.name):
            p.unlink()
            gone.append(p)
    return gone


@contextlib.contextmanager
def output_lock(folder: Path, command: str | None = None) -> Iterator[list[Path]]:
    """Hold `folder` for one command; yields the stale temporary files it removed."""
    from hmimic.io.artifacts import DISK_ERRORS, OutputError

    created = not folder.exists()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        lock = folder / LOCK_NAME
        _take(lock, command or " ".join(Path(a).name if i == 0 else a
                                       for i, a in enumerate(sys.argv)))
    except OSError as e:
        if e.errno not in DISK_ERRORS:
            raise
        raise OutputError(folder, e) from None
    try:
        yield clean_temporaries(folder)
    finally:
        with contextlib.suppress(FileNotFoundError):
            lock.unlink()
        if created:  # a command that failed before writing leaves no empty folder behind
            with contextlib.suppress(OSError):
                folder.rmdir()
