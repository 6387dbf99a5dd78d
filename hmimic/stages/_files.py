"""Shared by the stages (not a stage): writing figures and tables atomically (a temporary file
renamed onto the target, so nothing partial is left on disk), and one writer per output
folder."""

from __future__ import annotations

import functools
import inspect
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
