"""Shared by the stages (not a stage): writing figures and tables atomically (a temporary file
renamed onto the target, so nothing partial is left on disk)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from hmimic.io.artifacts import atomic_path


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
