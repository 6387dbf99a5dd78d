"""Rendered frames of a policy's gait above the reference clip's, same camera and timing.

Both rows start at a left-foot touchdown (kinematic contact rule on the sole positions) and
show one frame every `every_s` seconds, so a person can compare stride, knee bend, foot lift
and arm swing at a glance. The policy row comes from the simulated physics (recorded qpos), the
reference row is the retargeted clip posed kinematically in the same MuJoCo model.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.eval.gait import ContactRule, kinematic_contact, yaw_of

Array = NDArray[np.float64]


def first_left_touchdown(sole_pos_world_m: Array, dt_s: float, rule: ContactRule) -> int:
    """Index of the first frame where the left sole lands after a swing (0 if none)."""
    c = kinematic_contact(sole_pos_world_m, dt_s, rule)[:, 0]
    td = np.flatnonzero(c[1:] & ~c[:-1]) + 1
    return int(td[0]) if len(td) else 0


def frame_indices(n_frames: int, dt_s: float, start: int, count: int, every_s: float
                  ) -> NDArray[np.int64]:
    """`count` indices from `start`, `every_s` apart, clipped to the sequence."""
    idx = start + np.round(np.arange(count) * every_s / dt_s).astype(np.int64)
    return np.clip(idx, 0, n_frames - 1)


def render_poses(model: mujoco.MjModel, qpos: Array, size: tuple[int, int] = (360, 300),
                 distance_m: float = 3.6) -> list[NDArray[np.uint8]]:
    """One side-view image per row of qpos (K, nq); the camera follows the base at a fixed
    height and looks at the left side of the rows' mean heading (not each frame's pelvis yaw,
    which sways within a stride). Every pose is drawn with its base moved over the origin, so
    the scene's lights fall on a policy that has walked 20 m as on a clip near the start."""
    renderer = mujoco.Renderer(model, *size)
    d = mujoco.MjData(model)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.elevation = distance_m, -5.0
    yaw = yaw_of(qpos[:, 3:7])
    cam.azimuth = float(np.degrees(np.arctan2(np.sin(yaw).mean(), np.cos(yaw).mean()))) + 90.0
    images = []
    cam.lookat[:] = [0.0, 0.0, 0.8]
    for row in qpos:
        d.qpos[:] = row
        d.qpos[:2] = 0.0
        mujoco.mj_forward(model, d)
        renderer.update_scene(d, cam)
        images.append(renderer.render().copy())
    renderer.close()
    return images


def gait_frames_figure(model: mujoco.MjModel, rows: list[tuple[str, Array, Array, float]],
                       rule: ContactRule, count: int = 8, every_s: float = 0.15):
    """rows: (title, qpos (T, nq), sole positions (T, 2, 3), dt [s]) -> matplotlib figure with
    one row of `count` rendered frames each, all from their first left touchdown."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(rows), count, figsize=(1.6 * count, 2.3 * len(rows)),
                             squeeze=False)
    for r, (title, qpos, soles, dt) in enumerate(rows):
        idx = frame_indices(len(qpos), dt, first_left_touchdown(soles, dt, rule), count,
                            every_s)
        for k, (ax, img) in enumerate(zip(axes[r], render_poses(model, qpos[idx]), strict=True)):
            ax.imshow(img)
            ax.set_xticks([]), ax.set_yticks([])
            ax.set_xlabel(f"{(idx[k] - idx[0]) * dt:.2f} s", fontsize=7)
        axes[r, 0].set_ylabel(title, fontsize=8)
    fig.suptitle(f"side view from a left touchdown, one frame every {every_s:g} s", fontsize=9)
    fig.tight_layout()
    return fig
