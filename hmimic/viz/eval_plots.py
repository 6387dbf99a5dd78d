"""Figures of the evaluation report (arrays and tables in, matplotlib figures out)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402


def sweep_figure(series: pd.DataFrame, table: pd.DataFrame, title: str) -> Figure:
    """Commanded vs measured speed, vertical foot forces, detected gait per bin (Fig. 4)."""
    fig, ax = plt.subplots(3, 1, figsize=(10, 9), sharex=False)
    t = series["t_s"]
    ax[0].plot(t, series["command_m_s"], "k--", label="command")
    ax[0].plot(t, series["speed_heading_m_s"], alpha=0.4, label="measured (heading, instant)")
    ax[0].plot(t, series["cycle_speed_m_s"], lw=2, label="measured (per gait cycle)")
    ax[0].plot(t, series["speed_world_x_m_s"], alpha=0.6, label="measured (world x)")
    ax[0].set_ylabel("speed [m/s]")
    ax[0].legend(fontsize=8)
    ax[1].plot(t, series["force_z_l_n"], lw=0.8, label="left sole")
    ax[1].plot(t, series["force_z_r_n"], lw=0.8, label="right sole")
    ax[1].set_ylabel("vertical contact force [N]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(fontsize=8)
    if not table.empty:
        codes = {"stand": 0, "walk": 1, "mixed": 1.5, "run": 2, "fell": -1}
        x = np.arange(len(table))
        ax[2].bar(x, [codes.get(g, -1) for g in table["gait"]],
                  color=["tab:red" if g == "fell" else "tab:green" for g in table["gait"]])
        labels = (table["phase"].str[0] + " " + table["bin_m_s"] if "phase" in table
                  else table["bin_m_s"])
        ax[2].set_xticks(x, labels, rotation=60, fontsize=6)
        ax[2].set_yticks([-1, 0, 1, 1.5, 2], ["fell", "stand", "walk", "mixed", "run"])
        ax2 = ax[2].twinx()
        ax2.plot(x, table["step_freq_hz_l"], "o-", color="tab:red", label="step freq L [Hz]")
        ax2.set_ylabel("step frequency [Hz]")
        ax[2].set_xlabel("command bin [m/s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def turn_figure(table: pd.DataFrame, title: str) -> Figure:
    """Measured against commanded yaw rate, one line per forward speed, identity dashed."""
    fig, ax = plt.subplots(figsize=(5, 4.5))
    lim = max(1.0, float(np.nanmax(np.abs(table[["command_yaw_deg_s", "yaw_rate_deg_s"]]))))
    ax.plot([-lim, lim], [-lim, lim], "k--", lw=1, label="perfect tracking")
    for v, g in table.groupby("command_m_s"):
        ax.plot(g["command_yaw_deg_s"], g["yaw_rate_deg_s"], "o-", label=f"{v:g} m/s")
    ax.set_xlabel("commanded yaw rate [deg/s]")
    ax.set_ylabel("measured yaw rate [deg/s]")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def push_heatmap(table: pd.DataFrame, title: str) -> Figure:
    piv = table.pivot(index="direction", columns="magnitude_m_s", values="survival")
    order = [d for d in ("forward", "forward-left", "left", "back-left", "back", "back-right",
                         "right", "forward-right") if d in piv.index]
    piv = piv.loc[order]
    fig, ax = plt.subplots(figsize=(8, 4))
    im = ax.imshow(piv.to_numpy(), vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
    ax.set_xticks(range(piv.shape[1]), [f"{c:.1f}" for c in piv.columns])
    ax.set_yticks(range(piv.shape[0]), piv.index)
    for i in range(piv.shape[0]):
        for j in range(piv.shape[1]):
            ax.text(j, i, f"{piv.iat[i, j]:.2f}", ha="center", va="center", fontsize=7)
    ax.set_xlabel("push [m/s]")
    fig.colorbar(im, ax=ax, label="survival")
    ax.set_title(title)
    fig.tight_layout()
    return fig


def gait_bars(table: pd.DataFrame, keys: list[str], title: str) -> Figure:
    """Policy beside reference for each clip, one row per metric; the clip names once, under
    the last row, with room for each (issue 40: side-by-side panels overlapped them)."""
    n = len(table)
    fig, axes = plt.subplots(len(keys), 1, figsize=(max(8.0, 0.55 * n + 2.0), 1.9 * len(keys)),
                             sharex=True)
    x = np.arange(n)
    for ax, k in zip(np.atleast_1d(axes), keys, strict=True):
        ax.bar(x - 0.2, table[f"{k}_ref"], 0.4, label="reference")
        ax.bar(x + 0.2, table[f"{k}_policy"], 0.4, label="policy")
        ax.set_ylabel(k, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    last = np.atleast_1d(axes)[-1]
    last.set_xticks(x, table["clip"], rotation=35, ha="right", fontsize=7)
    np.atleast_1d(axes)[0].legend(fontsize=7, ncol=2)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def compare_figure(runs: dict[str, pd.DataFrame]) -> Figure:
    """Critic output on reference and policy samples and style reward over samples (Fig. 5)."""
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    for i, (name, df) in enumerate(runs.items()):
        x, colour = df["samples"] / 1e6, f"C{i % 10}"  # one colour per run in both panels
        for col, ls in (("critic/d_ref_mean", "-"), ("critic/d_gen_mean", "--")):
            if col in df:
                ax[0].plot(x, df[col].rolling(20, min_periods=1).mean(), ls, color=colour,
                           label=name if ls == "-" else None)
        if "reward/style_reward" in df:
            m = df["reward/style_reward"].rolling(20, min_periods=1).mean()
            ax[1].plot(x, m, color=colour, label=name)
            if "reward/style_reward_std" in df:
                s = df["reward/style_reward_std"].rolling(20, min_periods=1).mean()
                ax[1].fill_between(x, m - s, m + s, alpha=0.2, color=colour)
    ax[0].set_title("critic output D (solid: reference, dashed: policy)")
    ax[1].set_title("style reward (mean +- std)")
    for a in ax:
        a.set_xlabel("samples [M]")
        a.legend(fontsize=7)
    fig.tight_layout()
    return fig


def gait_speed_figure(table: pd.DataFrame, run_fit: dict | None, walk_refs: pd.DataFrame | None,
                      title: str) -> Figure:
    """Step frequency, stride, duty and peak force per command bin against the measured speed,
    beside the run clips' fit (lines with +-1 residual std) and the walk clips (points)."""
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    v = table["speed_heading_m_s"]
    for a, key, label in ((ax[0, 0], "step_freq_hz", "step frequency per foot [Hz]"),
                          (ax[0, 1], "stride_m", "stride [m]"), (ax[1, 0], "duty", "duty"),
                          (ax[1, 1], "peak_force_bw", "peak vertical force [body weights]")):
        y = (table[["step_freq_hz_l", "step_freq_hz_r"]].mean(axis=1) if key == "step_freq_hz"
             else table[key])
        a.scatter(v, y, c=[{"stand": 0, "walk": 1, "mixed": 2, "run": 3}.get(g, 4)
                           for g in table["gait"]], cmap="viridis", label="policy (per bin)")
        if run_fit and key in run_fit:
            f = run_fit[key]
            xs = np.linspace(2.3, 4.6, 20)
            mid = f["intercept"] + f["slope"] * xs
            a.plot(xs, mid, "r-", label="run clips' fit")
            a.fill_between(xs, mid - f["residual_std"], mid + f["residual_std"], color="r",
                           alpha=0.2)
        if walk_refs is not None and key in walk_refs:
            a.plot(walk_refs["speed_m_s"], walk_refs[key], "ks", label="walk clips")
        a.set_xlabel("measured speed along the heading [m/s]")
        a.set_ylabel(label)
        a.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
