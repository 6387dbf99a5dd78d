"""Robot description: the spec's model file (URDF or MJCF) loaded with pinocchio on a free-flyer
root, the actuated joints and their limits, extra frames (soles, toes, hands) and the frame tree
used by binding.

Two pinocchio models are kept: `full` (every model joint) gives the topology of the robot's
kinematic tree; `model` is reduced to the free flyer plus the actuated joints, with locked joints
(head, fingers, lidar) frozen at their configured values. Configurations of `model` are
pinocchio's: q = [base xyz (3), base quaternion (x, y, z, w) (4), actuated joints (n)].
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hmimic.errors import ConfigError, InputFileError, UnknownNameError
from hmimic.robot.spec import RobotSpec
from hmimic.skeleton.rotations import rpy_to_matrix, wxyz_to_xyzw

Array = NDArray[np.float64]


@dataclass
class RobotModel:
    config: RobotSpec  # the spec it was loaded from (with actuated_joints resolved: `spec`)
    urdf_path: str  # the model file (URDF or MJCF)
    full: pin.Model
    model: pin.Model
    actuated_joints: tuple[str, ...]
    q_lower: Array  # (n,) [rad]
    q_upper: Array  # (n,) [rad]
    v_max: Array  # (n,) [rad/s]
    effort_max: Array  # (n,) [N m]
    nominal_q: Array  # (n,) [rad]

    def stand_q(self) -> Array:
        """The nominal configuration with the config's stand_q overrides [rad]."""
        q = self.nominal_q.copy()
        for name, val in self.config.stand_q.items():
            q[self.actuated_joints.index(name)] = val
        return np.clip(q, self.q_lower, self.q_upper)

    def retarget_limits(self) -> tuple[Array, Array]:
        """Joint bounds of the retargeting IK [rad]: the model's, narrowed by the spec's
        retarget_q_limits (checked on load to lie inside them)."""
        lo, hi = self.q_lower.copy(), self.q_upper.copy()
        for name, (a, b) in self.config.retarget_q_limits.items():
            i = self.actuated_joints.index(name)
            lo[i], hi[i] = a, b
        return lo, hi

    @property
    def spec(self) -> RobotSpec:
        """The spec with the resolved actuated joints: what artifacts record."""
        return self.config.model_copy(update={"actuated_joints": self.actuated_joints})

    @property
    def num_actuated(self) -> int:
        return len(self.actuated_joints)

    @property
    def total_mass_kg(self) -> float:
        return float(sum(i.mass for i in self.model.inertias))

    @property
    def frame_names(self) -> list[str]:
        return [f.name for f in self.model.frames]

    def frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise UnknownNameError("robot frame", name, self.frame_names, self.urdf_path)
        return int(self.model.getFrameId(name))

    def configuration(self, q_act: Array, base_pos_m: Array | None = None,
                      base_quat_wxyz: Array | None = None) -> Array:
        """Pinocchio configuration of the reduced model from actuated joint values."""
        pos = np.zeros(3) if base_pos_m is None else np.asarray(base_pos_m, dtype=float)
        quat = np.array([1.0, 0, 0, 0]) if base_quat_wxyz is None else np.asarray(base_quat_wxyz)
        return np.concatenate([pos, wxyz_to_xyzw(quat), np.asarray(q_act, dtype=float)])

    def frame_poses(self, q_act: Array, names: list[str], base_pos_m: Array | None = None,
                    base_quat_wxyz: Array | None = None) -> tuple[Array, Array]:
        """World rotations (k, 3, 3) and positions (k, 3) [m] of named frames (pinocchio)."""
        data = self.model.createData()
        q = self.configuration(q_act, base_pos_m, base_quat_wxyz)
        pin.framesForwardKinematics(self.model, data, q)
        ids = [self.frame_id(n) for n in names]
        rot = np.stack([data.oMf[i].rotation for i in ids])
        pos = np.stack([data.oMf[i].translation for i in ids])
        return rot, pos

    def frame_ancestors(self, name: str) -> list[str]:
        """Names of the frames above `name` in the full model's frame tree, nearest first."""
        m = self.full
        if not m.existFrame(name):
            raise UnknownNameError("robot frame", name, [f.name for f in m.frames], self.urdf_path)
        out = []
        fid = m.getFrameId(name)
        while fid > 0:
            fid = m.frames[fid].parentFrame
            out.append(m.frames[fid].name)
        return out


def _add_extra_frames(model: pin.Model, config: RobotSpec, where: str) -> None:
    for name, spec in config.extra_frames.items():
        if not model.existFrame(spec.parent):
            raise UnknownNameError("parent link", spec.parent, [f.name for f in model.frames],
                                   f"{where}: extra_frames.{name}")
        pid = model.getFrameId(spec.parent)
        parent = model.frames[pid]
        local = pin.SE3(rpy_to_matrix(np.array(spec.rpy)), np.array(spec.xyz))
        model.addFrame(pin.Frame(name, parent.parentJoint, pid, parent.placement * local,
                                 pin.FrameType.OP_FRAME))


def load_robot(config: RobotSpec, full: pin.Model, urdf_path: str | Path) -> RobotModel:
    """Reduce the model file's pinocchio model (every joint, free flyer; `urdf_path` names the
    file) to the actuated joints; the spec's effort and velocity figures replace the file's
    where given."""
    where = f"{urdf_path}: robot spec {config.name}"  # errors name the model file
    names = list(full.names)
    if not full.existFrame(config.base_link):
        raise UnknownNameError("base link", config.base_link, [f.name for f in full.frames], where)
    q_ref = pin.neutral(full)
    lock_ids = []
    for jn, val in config.locked_joints.items():
        if jn not in names:
            raise UnknownNameError("joint", jn, names[2:], f"{where}: locked_joints")
        jid = full.getJointId(jn)
        lock_ids.append(jid)
        iq, nq = full.idx_qs[jid], full.nqs[jid]
        q_ref[iq:iq + nq] = [np.cos(val), np.sin(val)] if nq == 2 else [val]
    model = pin.buildReducedModel(full, lock_ids, q_ref)
    _add_extra_frames(full, config, where)
    _add_extra_frames(model, config, where)
    return _finish(config, str(urdf_path), full, model, where)


def _check_retarget_limits(config: RobotSpec, joints: tuple[str, ...], lo: Array, hi: Array,
                           where: str) -> None:
    for jn, (a, b) in config.retarget_q_limits.items():
        if jn not in joints:
            raise UnknownNameError("actuated joint", jn, joints, f"{where}: retarget_q_limits")
        i = joints.index(jn)
        if not lo[i] <= a < b <= hi[i]:
            raise ConfigError(f"{where}: field 'retarget_q_limits.{jn}': [{a}, {b}] is not an "
                              f"interval inside the model's limits [{lo[i]:.4g}, {hi[i]:.4g}]")


def _finish(config: RobotSpec, urdf: str, full: pin.Model, model: pin.Model,
            where: str) -> RobotModel:
    joints = tuple(model.names[2:])
    for jid in range(2, model.njoints):
        if model.nqs[jid] != 1:
            raise InputFileError(urdf, f"actuated joint {model.names[jid]} is not a 1-DoF joint;"
                                 " lock it in the robot config")
    iq = np.array([model.idx_qs[j] for j in range(2, model.njoints)])
    iv = np.array([model.idx_vs[j] for j in range(2, model.njoints)])
    lo, hi = model.lowerPositionLimit[iq].copy(), model.upperPositionLimit[iq].copy()
    nominal = np.clip(np.zeros(len(joints)), lo, hi)
    for jn, val in config.nominal_q.items():
        if jn not in joints:
            raise UnknownNameError("actuated joint", jn, joints, f"{where}: nominal_q")
        nominal[joints.index(jn)] = val
    for jn in config.stand_q:
        if jn not in joints:
            raise UnknownNameError("actuated joint", jn, joints, f"{where}: stand_q")
    _check_retarget_limits(config, joints, lo, hi, where)
    for role, frame in {**config.roles, **config.end_effectors}.items():
        if not model.existFrame(frame):
            raise UnknownNameError("robot frame", frame, [f.name for f in model.frames],
                                   f"{where}: roles/end_effectors.{role}")
    if config.actuated_joints is not None and tuple(config.actuated_joints) != joints:
        raise InputFileError(urdf, f"robot spec {config.name}: the model's actuated joints "
                             f"({len(joints)}) are not the spec's ({len(config.actuated_joints)}) "
                             "in the same order")
    v_max, effort = model.velocityLimit[iv].copy(), model.effortLimit[iv].copy()
    if config.actuators:
        for i, jn in enumerate(joints):
            g = config.actuator_for(jn)
            v_max[i] = g.velocity_rad_s if g.velocity_rad_s is not None else v_max[i]
            effort[i] = g.effort_nm if g.effort_nm is not None else effort[i]
    return RobotModel(config, urdf, full, model, joints, lo, hi, v_max, effort, nominal)
