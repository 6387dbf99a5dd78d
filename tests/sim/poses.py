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


def sole_error_m(m: mujoco.MjModel, clip, every: int = 7) -> float:
    """Largest distance [m] between the soles MuJoCo's kinematics put at a clip's states (every
    `every`-th frame) and the clip's own sole positions."""
    from hmimic.sim.reference import clip_mujoco_state

    qpos, _ = clip_mujoco_state(clip)
    soles = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n) for n in ("L_SOLE", "R_SOLE")]
    d = mujoco.MjData(m)
    err = 0.0
    for t in range(0, len(qpos), every):
        d.qpos[:] = qpos[t]
        mujoco.mj_kinematics(m, d)
        got = np.stack([d.site_xpos[i] for i in soles])
        err = max(err, float(np.abs(got - clip.feet_pos_world_m[t]).max()))
    return err
