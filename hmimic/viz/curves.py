"""Learning curves of a training run (metrics.parquet)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

PANELS = [("episode_length", "episode length [steps]"),
          ("reward/vel_lin", "r^V linear term"),
          ("reward/style_reward", "style reward r^S"),
          ("vel_x_abs_err", "|v*_x - v_x| [m/s]"),
          ("critic/d_ref_mean", "D(reference) mean"),
          ("critic/d_gen_mean", "D(policy) mean")]


def learning_curves(df: pd.DataFrame, title: str, smooth: int = 20) -> Figure:
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), constrained_layout=True)
    x = df["samples"] / 1e6
    for ax, (col, label) in zip(axes.ravel(), PANELS, strict=True):
        if col in df:
            ax.plot(x, df[col], color="0.8", lw=0.7)
            ax.plot(x, df[col].rolling(smooth, min_periods=1).mean(), color="tab:blue", lw=1.5)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("samples [M]", fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=11)
    return fig
