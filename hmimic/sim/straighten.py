"""Reference clips with their steady turn taken out ("straightened").

A clip that curves teaches the critic that walking means turning (the SFU walk's heading turns
about 25 deg/s), while the policy is commanded to go straight. Straightening turns frame k of a
clip about the world vertical by -w t_k, w being the clip's mean yaw rate (heading change over
its duration), and rebuilds the root path from the turned position increments. Every
base-frame quantity (linear velocity, feet, gravity, joints) is unchanged; the base's yaw rate
loses w. A clip with w = 0 comes back as it was.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.reference import ClipArrays
from hmimic.sim.spaces import quat_rotate
from hmimic.skeleton.rotations import base_yaw, quat_mul

Array = NDArray[np.float64]


def mean_yaw_rate(c: ClipArrays) -> float:
    """The clip's heading change over its duration [rad/s] (0 for a single frame)."""
    psi = base_yaw(c.root_quat_wxyz)
    return 0.0 if len(psi) < 2 else float((psi[-1] - psi[0]) * c.fps / (len(psi) - 1))


def _yaw_quat(angle_rad: Array) -> Array:
    z = np.zeros_like(angle_rad)
    return np.stack([np.cos(angle_rad / 2), z, z, np.sin(angle_rad / 2)], axis=-1)


def straighten_clip(c: ClipArrays, yaw_rate_rad_s: float | None = None) -> ClipArrays:
    """The clip turned by -w t about the vertical through its first root position (w: its
    mean yaw rate unless given); the name is kept (a straightened clip replaces the original)."""
    w = mean_yaw_rate(c) if yaw_rate_rad_s is None else yaw_rate_rad_s
    t_s = np.arange(len(c.q)) / c.fps
    q_turn = _yaw_quat(-w * t_s)
    step = np.diff(c.root_pos_m, axis=0)
    step_turned = quat_rotate(_yaw_quat(-w * (t_s[1:] + t_s[:-1]) / 2), step)
    root = c.root_pos_m[0] + np.concatenate([np.zeros((1, 3)), np.cumsum(step_turned, axis=0)])
    root[:, 2] = c.root_pos_m[:, 2]
    feet_rel = c.feet_pos_world_m - c.root_pos_m[:, None]
    feet = root[:, None] + np.stack([quat_rotate(q_turn, feet_rel[:, i]) for i in range(2)],
                                    axis=1)
    ang = quat_rotate(q_turn, c.root_ang_vel_world) - np.array([0.0, 0.0, w])
    return dataclasses.replace(
        c, root_pos_m=root, root_quat_wxyz=quat_mul(q_turn, c.root_quat_wxyz),
        root_lin_vel_world=quat_rotate(q_turn, c.root_lin_vel_world),
        root_ang_vel_world=ang, feet_pos_world_m=feet)
