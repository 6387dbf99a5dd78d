"""A per-frame differential-IK baseline with mink (the approach of GMR), on the same targets.

mink is optional (`pip install 'hmimic[bench]'`); it solves one QP per step for joint
velocities under velocity and position limits. The robot model is MuJoCo's import of the same
URDF with the root welded, the locked joints made fixed and sites for hmimic's extra frames.
"""

from __future__ import annotations

import time
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.robot.spec import RobotSpec
from hmimic.skeleton.rotations import matrix_to_quat_wxyz, rpy_to_matrix

Array = NDArray[np.float64]


def mujoco_fixed_base(urdf_xml: str, config: RobotSpec) -> mujoco.MjModel:
    """MuJoCo model of the URDF (root welded) with locked joints fixed and extra-frame sites."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(urdf_xml)
    for j in root.findall("joint"):
        if j.get("name") in config.locked_joints:
            j.set("type", "fixed")
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", {"fusestatic": "false"})
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    return _with_extra_frames(spec, config)


def mujoco_fixed_base_mjcf(path: str, config: RobotSpec) -> mujoco.MjModel:
    """MuJoCo model of an MJCF robot with its free joint, locked joints and keyframes removed
    (the base welded to the world, as in the URDF case) and extra-frame sites."""
    spec = mujoco.MjSpec.from_file(path)
    base = spec.body(config.base_link)
    base.pos, base.quat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]  # targets are base-local
    for j in list(spec.joints):
        if j.type == mujoco.mjtJoint.mjJNT_FREE or j.name in config.locked_joints:
            spec.delete(j)
    for k in list(spec.keys):  # their qpos sizes no longer match
        spec.delete(k)
    return _with_extra_frames(spec, config)


def _with_extra_frames(spec: mujoco.MjSpec, config: RobotSpec) -> mujoco.MjModel:
    for name, fr in config.extra_frames.items():
        quat = matrix_to_quat_wxyz(rpy_to_matrix(np.array(fr.rpy)))
        spec.body(fr.parent).add_site(name=name, pos=list(fr.xyz), quat=list(quat))
    return spec.compile()


def _frame(model: mujoco.MjModel, name: str) -> tuple[str, str]:
    """mink frame of a key point: an extra-frame site, the body of a joint (both URDF imports
    and MJCF put a joint at its body's origin; checked), else a body of that name."""
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name) >= 0:
        return name, "site"
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    if j >= 0:
        if np.abs(model.jnt_pos[j]).max() > 1e-9:
            raise ValueError(f"joint {name} is not at its body's origin")
        return model.body(model.jnt_bodyid[j]).name, "body"
    return name.replace("JOINT", "LINK"), "body"  # a locked URDF joint: its child link


def run_mink(model: mujoco.MjModel, joint_names: tuple[str, ...], q0: Array, v_max: Array,
             key_frames: list[str], ee_frames: list[str], key_local: Array, ee_pos: Array,
             ee_rot: Array, dt: float, rot_m_per_rad: float, substeps: int = 3,
             damping: float = 1e-3) -> tuple[Array, float]:
    """Joint trajectory (T, n) in hmimic's joint order and frames/s."""
    import mink

    adr = np.array([model.joint(n).qposadr[0] for n in joint_names])
    cfg = mink.Configuration(model)
    q = cfg.q.copy()
    q[adr] = q0
    cfg.update(q)
    tasks = [mink.FrameTask(*_frame(model, f), position_cost=1.0, orientation_cost=0.0)
             for f in key_frames]
    tasks += [mink.FrameTask(*_frame(model, f), position_cost=1.0,
                             orientation_cost=rot_m_per_rad) for f in ee_frames]
    vel = {n: v for n, v in zip(joint_names, v_max, strict=True)}
    limits = [mink.ConfigurationLimit(model), mink.VelocityLimit(model, vel)]
    out = np.empty((len(key_local), len(joint_names)))
    t0 = time.perf_counter()
    for t in range(len(key_local)):
        targets = [mink.SE3.from_translation(p) for p in key_local[t]]
        targets += [mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(r), p)
                    for r, p in zip(ee_rot[t], ee_pos[t], strict=True)]
        for task, target in zip(tasks, targets, strict=True):
            task.set_target(target)
        for _ in range(substeps):
            v = mink.solve_ik(cfg, tasks, dt / substeps, solver="daqp", damping=damping,
                              limits=limits)
            cfg.integrate_inplace(v, dt / substeps)
        out[t] = cfg.q[adr]
    return out, len(key_local) / (time.perf_counter() - t0)


def trajectory_metrics(q: Array, key_err: Array, q_lower: Array, q_upper: Array, v_max: Array,
                       dt: float) -> dict[str, Any]:
    vel = np.abs(np.diff(q, axis=0)) / dt
    return {"key_joint_err_mean_m": float(key_err.mean()),
            "joint_limit_violations": int(np.sum((q < q_lower - 1e-9) | (q > q_upper + 1e-9))),
            "joint_vel_limit_violations": int(np.sum(vel > v_max * (1 + 1e-9) + 1e-12))}
