"""Coordinate transformation (HumanMimic Sec. III): source FK -> robot key-joint and
end-effector targets in the robot's root frame, at the output rate.

Source world positions and rotations are resampled first (linear / slerp). The robot root
follows the source root: position scaled by the leg-length ratio, orientation carried over
(R_root = R_facing R_src_root R_facing^T). Key joints are the source's vectors between successive
key joints, rotated to face +X, scaled by s_k and re-summed from the root. End-effector goals:
R_e = R_facing R_src_e rot_offset, p_e = p_anchor + R_e offset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hmimic.retarget.post import resample_linear, resample_rotations, resample_times
from hmimic.skeleton.binding import Binding, scaled_primitive
from hmimic.skeleton.tree import Motion, forward_kinematics

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Targets:
    """Targets at the output rate; world quantities are Z-up [m], 'local' ones root frame."""

    t_s: Array  # (T,)
    root_pos_m: Array  # (T, 3) world
    root_rot: Array  # (T, 3, 3) world
    key_pos_world_m: Array  # (T, n, 3), all key joints incl. the root
    ee_pos_world_m: Array  # (T, e, 3)
    ee_rot_world: Array  # (T, e, 3, 3)
    src_pos_world_m: Array  # (T, J, 3) source joints, facing-aligned (for plots)

    def local(self) -> tuple[Array, Array, Array]:
        """Key positions (T, n, 3), EE positions (T, e, 3), EE rotations (T, e, 3, 3) in the
        root frame."""
        rt = np.swapaxes(self.root_rot, -1, -2)
        key = np.einsum("tab,tkb->tka", rt, self.key_pos_world_m - self.root_pos_m[:, None])
        eep = np.einsum("tab,tkb->tka", rt, self.ee_pos_world_m - self.root_pos_m[:, None])
        eer = np.einsum("tab,tkbc->tkac", rt, self.ee_rot_world)
        return key, eep, eer


def build_targets(motion: Motion, binding: Binding, fps_out: float,
                  skip_first: int = 0, rest_aligned: bool = True) -> Targets:
    skel = motion.skeleton
    rot, pos = forward_kinematics(skel.parents, motion.local_rot, motion.local_pos_m)
    rot, pos = rot[skip_first:], pos[skip_first:]
    t = resample_times(len(pos), motion.fps, fps_out)
    key_idx = [skel.index(k.source) for k in binding.key_joints]
    ee_idx = [skel.index(e.source) for e in binding.end_effectors]
    root_i = key_idx[0]
    pos_r = resample_linear(pos, motion.fps, t)
    rot_r = resample_rotations(rot[:, [root_i] + ee_idx], motion.fps, t)
    fr = binding.facing_rot
    root_pos = binding.leg_ratio * (pos_r[:, root_i] @ fr.T)
    root_rot = fr @ rot_r[:, 0] @ fr.T
    carrier_rot = None
    if rest_aligned:
        carriers = {b.child: skel.index(b.carrier) for b in binding.bones}
        idx = [carriers.get(i, root_i) for i in range(len(key_idx))]
        rc = resample_rotations(rot[:, idx], motion.fps, t)
        carrier_rot = fr @ rc @ fr.T
    keys = scaled_primitive(binding, pos_r[:, key_idx], root_pos, carrier_rot)
    ee_rot = np.stack([fr @ rot_r[:, 1 + i] @ e.rot_offset
                       for i, e in enumerate(binding.end_effectors)], axis=1)
    ee_pos = np.stack([keys[:, e.anchor] + ee_rot[:, i] @ e.offset_m
                       for i, e in enumerate(binding.end_effectors)], axis=1)
    return Targets(t, root_pos, root_rot, keys, ee_pos, ee_rot, pos_r @ fr.T)

