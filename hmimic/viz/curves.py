"""Learning curves of a training run (metrics.parquet)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

#: (columns, title, y scale); several columns share a panel
PANELS: list[tuple[tuple[str, ...], str, str]] = [
    (("episode_length",), "episode length [steps]", "linear"),
    (("reward/vel_lin",), "r^V linear term", "linear"),
    (("reward/style_reward",), "style reward r^S (mean per iteration, symlog)", "symlog"),
    (("vel_x_abs_err",), "|v*_x - v_x| [m/s]", "linear"),
    (("critic/d_ref_mean", "critic/d_gen_mean"), "critic D: reference / policy", "linear"),
    (("samples_per_s",), "training samples/s", "linear"),
]
COLORS = ("tab:blue", "tab:orange")


def learning_curves(df: pd.DataFrame, title: str, smooth: int = 20) -> Figure:
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), constrained_layout=True)
    x = df["samples"] / 1e6
    for ax, (cols, label, scale) in zip(axes.ravel(), PANELS, strict=True):
        for col, color in zip(cols, COLORS, strict=False):
            if col in df:
                ax.plot(x, df[col], color="0.8", lw=0.7)
                ax.plot(x, df[col].rolling(smooth, min_periods=1).mean(), color=color, lw=1.5,
                        label=col.split("/")[-1])
        if scale == "symlog":
            ax.set_yscale("symlog", linthresh=0.01)
        if len(cols) > 1:
            ax.legend(fontsize=7)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("samples [M]", fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=11)
    return fig
