"""Observation and style-feature spaces of HumanMimic (Sec. IV-A), as pure array functions.

Actor/critic observation (102): base angular velocity (base frame, 3), velocity command (3),
projected gravity (3), joint positions (31), joint velocities (31), last actions (31).
Style feature (78): base height (1), base linear velocity (base frame, 3), base angular
velocity (base frame, 3), projected gravity (3), joint positions (31), joint velocities (31),
both feet positions relative to the base, in the base frame (6).

The same `style_features` serves simulator states and retargeted reference clips. Quaternions
are (w, x, y, z) (see hmimic.skeleton.rotations).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

POLICY_OBS_DIM = 102
STYLE_DIM = 78
GRAVITY_WORLD = np.array([0.0, 0.0, -1.0])


def quat_rotate_inverse(q_wxyz: Array, v: Array) -> Array:
    """R(q)^T v for batches: world vectors (..., 3) into the frame of q (..., 4)."""
    w = q_wxyz[..., :1]
    u = -q_wxyz[..., 1:]  # the conjugate rotates world -> body
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def quat_rotate(q_wxyz: Array, v: Array) -> Array:
    """R(q) v for batches: body vectors (..., 3) into the world."""
    w, u = q_wxyz[..., :1], q_wxyz[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def projected_gravity(base_quat_wxyz: Array) -> Array:
    """Unit gravity direction in the base frame, (..., 3)."""
    return quat_rotate_inverse(base_quat_wxyz, np.broadcast_to(GRAVITY_WORLD,
                                                               base_quat_wxyz.shape[:-1] + (3,)))


def policy_observation(base_ang_vel_base: Array, command: Array, proj_gravity: Array,
                       q: Array, dq: Array, last_action: Array) -> Array:
    """(N, 102) actor/critic observation, in the paper's order."""
    return np.concatenate([base_ang_vel_base, command, proj_gravity, q, dq, last_action], axis=-1)


def style_features(base_height_m: Array, base_lin_vel_base: Array, base_ang_vel_base: Array,
                   proj_gravity: Array, q: Array, dq: Array, feet_pos_base: Array) -> Array:
    """(N, 78) style feature; feet_pos_base is (N, 2, 3) or (N, 6)."""
    feet = feet_pos_base.reshape(feet_pos_base.shape[0], -1)
    return np.concatenate([base_height_m.reshape(-1, 1), base_lin_vel_base, base_ang_vel_base,
                           proj_gravity, q, dq, feet], axis=-1)


def stack_transitions(features: Array, n: int) -> Array:
    """Critic input from a (T, 78) sequence: rows (s_t, ..., s_t+n), shape (T - n, 78 (n + 1))."""
    t = features.shape[0] - n
    return np.concatenate([features[i:i + t] for i in range(n + 1)], axis=-1)
