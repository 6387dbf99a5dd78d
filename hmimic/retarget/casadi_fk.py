"""Symbolic forward kinematics in CasADi: the twin of `hmimic.robot.kinematics.fk_frames`.

The installed `pin` wheel has no `pinocchio.casadi`, so the same joint list (placements, axes)
is evaluated with CasADi SX expressions; tests compare it with the numpy version and with
pinocchio to 1e-9 m, and its Jacobian with finite differences.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from hmimic.robot.kinematics import KinematicTree


def _axis_rot(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    k = ca.DM([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return ca.DM.eye(3) + ca.sin(angle) * k + (1.0 - ca.cos(angle)) * (k @ k)


def fk_frames_sx(tree: KinematicTree, q: ca.SX) -> tuple[list[ca.SX], list[ca.SX]]:
    """Rotations (3x3) and positions (3x1) of the tree's frames in the base frame."""
    rot: list[ca.SX] = []
    pos: list[ca.SX] = []
    for j, par in enumerate(tree.parents):
        rp = ca.SX.eye(3) if par < 0 else rot[par]
        pp = ca.SX.zeros(3) if par < 0 else pos[par]
        pos.append(pp + rp @ ca.DM(tree.joint_pos_m[j]))
        rot.append(rp @ ca.DM(tree.joint_rot[j]) @ _axis_rot(tree.axes[j], q[j]))
    f_rot, f_pos = [], []
    for i, j in enumerate(tree.frame_joint):
        rp = ca.SX.eye(3) if j < 0 else rot[j]
        pp = ca.SX.zeros(3) if j < 0 else pos[j]
        f_rot.append(rp @ ca.DM(tree.frame_rot[i]))
        f_pos.append(pp + rp @ ca.DM(tree.frame_pos_m[i]))
    return f_rot, f_pos


def fk_function(tree: KinematicTree) -> ca.Function:
    """CasADi Function q -> (positions 3xk, rotations as a 3x3k block row)."""
    q = ca.SX.sym("q", len(tree.joint_names))
    rot, pos = fk_frames_sx(tree, q)
    return ca.Function("fk", [q], [ca.horzcat(*pos), ca.horzcat(*rot)], ["q"], ["pos", "rot"])
