"""Shared by the stages (not a stage): writing figures and tables atomically (a temporary file
renamed onto the target, so nothing partial is left on disk), and one writer per output
folder."""

from __future__ import annotations

import functools
import inspect
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import pandas as pd

from hmimic.io.artifacts import atomic_path
from hmimic.io.locks import output_lock

F = TypeVar("F", bound=Callable[..., Any])


def save_fig(fig: Any, path: Path, dpi: int = 80) -> str:
    """A matplotlib figure as PNG (the format follows the suffix); returns the file name."""
    import matplotlib.pyplot as plt

    with atomic_path(path, keep_suffix=True) as tmp:
        fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    return path.name


def save_table(df: pd.DataFrame, path: Path) -> str:
    with atomic_path(path) as tmp:
        df.to_parquet(tmp, index=False)
    return path.name


def locked_output(arg: str, command: str) -> Callable[[F], F]:
    """Run a stage function holding its output folder (the argument named `arg`): a second
    command on the same folder refuses with a clear message (hmimic.io.locks), and the
    temporary files of a killed earlier run there are removed first."""
    def deco(fn: F) -> F:
        sig = inspect.signature(fn)

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            with output_lock(Path(sig.bind(*args, **kwargs).arguments[arg]), command):
                return fn(*args, **kwargs)
        return wrapper  # type: ignore[return-value]
    return deco


#: what an evaluation's sim-to-sim protocols export into the report folder
EXPORT_FILES = ("export/policy.json", "export/policy.onnx", "export/policy.ts")


def previous_outputs(out: Path) -> list[str]:
    """The files an earlier evaluation wrote into `out` (its summary.json's list; an older
    one without the list: its tables, figures and videos), [] where `out` holds none."""
    old = out / "summary.json"
    if not old.is_file():
        return []
    try:
        prev = json.loads(old.read_text())
    except (OSError, ValueError):
        return []
    if prev.get("schema", {}).get("name") != "hmimic.evaluation":
        return []  # not an evaluation's folder: nothing here is ours to remove
    if "files" in prev:
        return list(prev["files"])
    return [p.name for ext in ("parquet", "png", "mp4") for p in out.glob(f"*.{ext}")]


def remove_stale(out: Path, previous: list[str], written: set[str]) -> None:
    """Remove what the earlier evaluation wrote and this one did not (a report's folder holds
    one report: no tables of a protocol that did not run beside it)."""
    for f in previous:
        if f in written or (f.startswith("export/") and any(w.startswith("export/")
                                                            for w in written)):
            continue
        (out / f).unlink(missing_ok=True)


def json_records(df: pd.DataFrame) -> list[dict[str, Any]]:
    """A table as JSON-safe rows (NaN as null), as every summary.json stores its tables."""
    return json.loads(df.to_json(orient="records"))
