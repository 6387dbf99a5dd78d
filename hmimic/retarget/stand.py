"""The synthesised standstill clip: the robot's stance held still, soles flat on the floor."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hmimic.robot.kinematics import KinematicTree, fk_frames

Array = NDArray[np.float64]


@dataclass(frozen=True)
class StandClip:
    t_s: Array
    root_pos_m: Array
    root_quat_wxyz: Array
    q: Array
    frame_pos_world_m: Array
    contact: NDArray[np.bool_]


def standstill(tree: KinematicTree, q_stand: Array, sole_frames: list[str],
               corners_m: Array, duration_s: float, fps: float) -> StandClip:
    """Hold q_stand for duration_s; the root height puts the lowest sole point on z = 0."""
    n = int(round(duration_s * fps)) + 1
    rot, pos = fk_frames(tree, q_stand[None])
    ids = [tree.frame_index(s) for s in sole_frames]
    pts = pos[0, ids][:, None] + np.einsum("fab,fcb->fca", rot[0, ids], corners_m[:len(ids)])
    root = np.array([0.0, 0.0, -float(pts[..., 2].min())])
    frame_pos = np.broadcast_to(pos[0] + root, (n,) + pos.shape[1:]).copy()
    return StandClip(np.arange(n) / fps, np.tile(root, (n, 1)), np.tile([1.0, 0, 0, 0], (n, 1)),
                     np.tile(q_stand, (n, 1)), frame_pos, np.ones((n, len(ids)), dtype=bool))
