"""Robot forward kinematics as a plain joint list, independent of pinocchio's runtime.

`KinematicTree` is extracted once from the reduced pinocchio model: for each actuated joint its
parent, its fixed placement in the parent joint frame and its rotation axis; for each frame its
parent joint and placement. `fk_frames` evaluates it with numpy over a batch of configurations.
The expressions use only matrix products, sums and sin/cos of single joint angles, so the
CasADi twin of the retarget stage mirrors them one to one (and is tested against this and
against pinocchio).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hmimic.robot.model import RobotModel

Array = NDArray[np.float64]

_AXIS_BY_SHORTNAME = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0),
                      "JointModelRZ": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class KinematicTree:
    joint_names: tuple[str, ...]  # actuated joints, q order
    parents: NDArray[np.int64]  # parent actuated joint, -1 for the floating base
    joint_rot: Array  # (n, 3, 3) placement rotation in the parent joint frame
    joint_pos_m: Array  # (n, 3) placement translation in the parent joint frame [m]
    axes: Array  # (n, 3) unit rotation axes in the joint frame
    frame_names: tuple[str, ...]
    frame_joint: NDArray[np.int64]  # (k,) actuated joint carrying the frame, -1 for the base
    frame_rot: Array  # (k, 3, 3)
    frame_pos_m: Array  # (k, 3) [m]

    def frame_index(self, name: str) -> int:
        return self.frame_names.index(name)


def tree_from_robot(robot: RobotModel, frames: list[str] | None = None) -> KinematicTree:
    """Extract the joint list (and the named frames, default all) from the reduced model."""
    m = robot.model
    axes = []
    for jid in range(2, m.njoints):
        j = m.joints[jid]
        short = j.shortname()
        if short in _AXIS_BY_SHORTNAME:
            axes.append(_AXIS_BY_SHORTNAME[short])
        elif short == "JointModelRevoluteUnaligned":
            axes.append(tuple(np.asarray(j.extract().axis, dtype=float)))
        else:
            raise ValueError(f"unsupported joint type {short} for {m.names[jid]}")
    place = [m.jointPlacements[jid] for jid in range(2, m.njoints)]
    names = frames if frames is not None else [f.name for f in m.frames if f.parentJoint >= 1]
    fids = [robot.frame_id(n) for n in names]
    return KinematicTree(
        joint_names=tuple(m.names[2:]),
        parents=np.array([m.parents[jid] - 2 for jid in range(2, m.njoints)], dtype=np.int64),
        joint_rot=np.stack([p.rotation for p in place]),
        joint_pos_m=np.stack([p.translation for p in place]),
        axes=np.asarray(axes, dtype=np.float64),
        frame_names=tuple(names),
        frame_joint=np.array([m.frames[i].parentJoint - 2 for i in fids], dtype=np.int64),
        frame_rot=np.array([m.frames[i].placement.rotation for i in fids]).reshape(-1, 3, 3),
        frame_pos_m=np.array([m.frames[i].placement.translation for i in fids]).reshape(-1, 3),
    )


def _axis_rot(axis: Array, angle: Array) -> Array:
    """Rodrigues rotation for one joint over a batch of angles (B,): (B, 3, 3)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def fk_joints(tree: KinematicTree, q: Array, base_rot: Array | None = None,
              base_pos_m: Array | None = None) -> tuple[Array, Array]:
    """World rotations (B, n, 3, 3) and positions (B, n, 3) of every actuated joint frame."""
    q = np.atleast_2d(np.asarray(q, dtype=np.float64))
    b = q.shape[0]
    r0 = np.broadcast_to(np.eye(3) if base_rot is None else base_rot, (b, 3, 3))
    p0 = np.broadcast_to(np.zeros(3) if base_pos_m is None else base_pos_m, (b, 3))
    rot = np.empty((b, len(tree.joint_names), 3, 3))
    pos = np.empty((b, len(tree.joint_names), 3))
    for j, par in enumerate(tree.parents):
        rp, pp = (r0, p0) if par < 0 else (rot[:, par], pos[:, par])
        pos[:, j] = pp + rp @ tree.joint_pos_m[j]
        rot[:, j] = rp @ tree.joint_rot[j] @ _axis_rot(tree.axes[j], q[:, j])
    return rot, pos


def fk_frames(tree: KinematicTree, q: Array, base_rot: Array | None = None,
              base_pos_m: Array | None = None) -> tuple[Array, Array]:
    """World rotations (B, k, 3, 3) and positions (B, k, 3) [m] of the tree's frames."""
    jr, jp = fk_joints(tree, q, base_rot, base_pos_m)
    b = jr.shape[0]
    r0 = np.broadcast_to(np.eye(3) if base_rot is None else base_rot, (b, 3, 3))
    p0 = np.broadcast_to(np.zeros(3) if base_pos_m is None else base_pos_m, (b, 3))
    rot = np.empty((b, len(tree.frame_names), 3, 3))
    pos = np.empty((b, len(tree.frame_names), 3))
    for i, j in enumerate(tree.frame_joint):
        rp, pp = (r0, p0) if j < 0 else (jr[:, j], jp[:, j])
        rot[:, i] = rp @ tree.frame_rot[i]
        pos[:, i] = pp + rp @ tree.frame_pos_m[i]
    return rot, pos
