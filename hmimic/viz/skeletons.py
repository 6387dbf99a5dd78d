"""Side-by-side skeleton plots for the binding stage."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

Array = NDArray[np.float64]


def _draw(ax, pos: Array, parents, key_idx: list[int], plane: tuple[int, int], color: str,
          lw: float = 1.2, label: str | None = None) -> None:
    a, b = plane
    for j, p in enumerate(parents):
        if p >= 0:
            ax.plot([pos[p, a], pos[j, a]], [pos[p, b], pos[j, b]], color=color, lw=lw,
                    label=label if label and j == 1 else None)
    if key_idx:
        ax.scatter(pos[key_idx, a], pos[key_idx, b], s=14, color=color, zorder=3,
                   edgecolors="k", linewidths=0.4)


def binding_figure(src_pos: Array, src_parents, src_keys: list[int], rob_pos: Array, rob_parents,
                   rob_keys: list[int], prim_src: Array, prim_rob: Array, prim_parents: list[int],
                   title: str) -> Figure:
    """Front (Y-Z) and side (X-Z) views: source, robot, and the bound primitive skeletons.

    prim_src: source primitive skeleton with bones scaled by s_k and re-summed from the robot's
    root (what the retarget stage feeds the IK); prim_rob: the robot's primitive skeleton.
    """
    fig, axes = plt.subplots(2, 3, figsize=(12, 8), constrained_layout=True)
    views = [((1, 2), "front (Y-Z)"), ((0, 2), "side (X-Z)")]
    for row, (plane, vname) in enumerate(views):
        _draw(axes[row, 0], src_pos, src_parents, src_keys, plane, "tab:blue")
        _draw(axes[row, 1], rob_pos, rob_parents, rob_keys, plane, "tab:red")
        _draw(axes[row, 2], prim_rob, prim_parents, list(range(len(prim_parents))), plane,
              "tab:red", lw=2.5, label="robot primitive")
        _draw(axes[row, 2], prim_src, prim_parents, list(range(len(prim_parents))), plane,
              "tab:blue", lw=1.2, label="source x ratios")
        pts = np.vstack([src_pos, rob_pos, prim_src, prim_rob])[:, list(plane)]
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        mid, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2 + 0.05, 0.3)
        for col, name in enumerate(("source skeleton (rest)", "robot skeleton (nominal)",
                                    "primitive skeleton")):
            ax = axes[row, col]
            ax.set_xlim(mid[0] - half, mid[0] + half)
            ax.set_ylim(mid[1] - half, mid[1] + half)
            ax.set_aspect("equal")
            ax.grid(alpha=0.3)
            ax.set_title(f"{name}, {vname}", fontsize=9)
            ax.set_xlabel("m")
        axes[row, 2].legend(fontsize=7, loc="lower right")
    fig.suptitle(title, fontsize=11)
    return fig
