"""Filmstrip of a retargeted clip: source skeleton beside the robot, a few frames, side view."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

Array = NDArray[np.float64]


def _bones(ax, pos: Array, parents, color: str, lw: float, mask=None) -> None:
    for j, p in enumerate(parents):
        if p >= 0 and (mask is None or mask[j]):
            ax.plot([pos[p, 0], pos[j, 0]], [pos[p, 2], pos[j, 2]], color=color, lw=lw)


def filmstrip_figure(src_pos: Array, src_parents, rob_pos: Array, rob_parents, t_s: Array,
                     frames: list[int], title: str, heading: Array, gap_m: float = 0.9,
                     src_mask=None) -> Figure:
    """src_pos (T, J, 3) and rob_pos (T, K, 3) world positions [m], seen from the side:
    the horizontal axis is `heading` (a unit vector in the ground plane), up is Z.

    In each panel the source is drawn gap_m behind the robot, both on the floor z = 0;
    src_mask (J,) selects the source bones to draw (e.g. without helper joints)."""
    side = np.array([[heading[0], heading[1], 0.0], [-heading[1], heading[0], 0.0],
                     [0.0, 0.0, 1.0]])
    src_pos, rob_pos = src_pos @ side.T, rob_pos @ side.T
    fig, axes = plt.subplots(1, len(frames), figsize=(2.6 * len(frames), 3.6), squeeze=False,
                             constrained_layout=True)
    floor = float(src_pos[..., 2].min())
    for ax, f in zip(axes[0], frames, strict=True):
        r0 = rob_pos[f, 0]
        s = src_pos[f] - [src_pos[f, 0, 0] - r0[0] + gap_m, src_pos[f, 0, 1] - r0[1], floor]
        _bones(ax, s, src_parents, "tab:blue", 1.2, src_mask)
        _bones(ax, rob_pos[f], rob_parents, "tab:red", 2.0)
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_xlim(r0[0] - gap_m - 0.7, r0[0] + 0.7)
        ax.set_ylim(-0.05, 1.9)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t_s[f]:.2f} s", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0, 0].set_ylabel("z [m]  (blue: source, red: robot)", fontsize=8)
    fig.suptitle(title, fontsize=10)
    return fig
