"""Episode terminations as pure functions of the simulated state: falls and unstable physics."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]


def fallen(base_height_m: Array, min_height_m: float, non_foot_contacts: Array) -> Mask:
    """Base below min_height_m (above the ground under it), or any body but the soles touching
    the terrain."""
    return (base_height_m < min_height_m) | (non_foot_contacts > 0)


def unstable(state: Array, qvel: Array, time_before_s: Array, dt_s: float,
             max_joint_vel_rad_s: float) -> Mask:
    """NaN / infinite states, huge velocities, or a simulation MuJoCo reset itself (its time
    restarted at 0)."""
    return (~np.isfinite(state).all(axis=1)
            | (np.abs(qvel).max(axis=1) > max_joint_vel_rad_s)
            | (state[:, 0] < time_before_s + 0.5 * dt_s))
