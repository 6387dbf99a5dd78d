"""A random posed robot in a MuJoCo model, for kinematics checks against pinocchio."""

from __future__ import annotations

import mujoco
import numpy as np


def random_pose(robot, m: mujoco.MjModel, seed: int, base_pos_m: list[float]
                ) -> tuple[mujoco.MjData, np.ndarray, np.ndarray]:
    """(data after mj_kinematics, joint angles within the limits, unit base quaternion wxyz)."""
    d = mujoco.MjData(m)
    rng = np.random.default_rng(seed)
    q = rng.uniform(robot.q_lower, robot.q_upper)
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    d.qpos[:3], d.qpos[3:7], d.qpos[7:] = base_pos_m, quat, q
    mujoco.mj_kinematics(m, d)
    return d, q, quat
