"""Which way a mocap subject travels and which way it faces, from joint positions alone.

Two facing cues that do not depend on the root's own orientation convention: the hip line
(forward is the left-to-right hip vector turned -90 deg about the vertical) and the feet (ankle
to toe, both feet). A clip whose travel direction is far from both is a sideways (or backwards)
motion, not a forward walk: CMU 143_41 "sneak" travels along +91 deg while hips and toes face
170 deg (tests/test_clip_heading.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Heading:
    speed_m_s: float  # root displacement over the clip / duration (horizontal)
    travel_deg: float  # direction of that displacement (world, Z-up, from +x)
    hips_deg: float  # circular mean of the hip line's forward direction
    feet_deg: float  # circular mean of the ankle-to-toe direction of both feet

    @property
    def travel_vs_facing_deg(self) -> float:
        """|travel - facing| (facing: the circular mean of both cues), in [0, 180]."""
        facing = _circ_mean(np.array([self.hips_deg, self.feet_deg]))
        return float(abs((self.travel_deg - facing + 180.0) % 360.0 - 180.0))


def _circ_mean(deg: Array) -> float:
    return float(np.degrees(np.angle(np.mean(np.exp(1j * np.radians(deg))))))


def _direction_deg(v_xy: Array) -> Array:
    return np.degrees(np.arctan2(v_xy[..., 1], v_xy[..., 0]))


def clip_heading(pos_m: Array, fps: float, root: int, l_hip: int, r_hip: int,
                 l_ankle: int, l_toe: int, r_ankle: int, r_toe: int) -> Heading:
    """`pos_m` (F, J, 3): world joint positions (Z up); the rest are joint indices."""
    disp = pos_m[-1, root, :2] - pos_m[0, root, :2]
    duration = (len(pos_m) - 1) / fps
    left = pos_m[:, l_hip, :2] - pos_m[:, r_hip, :2]
    forward = np.stack([left[:, 1], -left[:, 0]], axis=1)  # left turned -90 deg
    feet = np.concatenate([pos_m[:, l_toe, :2] - pos_m[:, l_ankle, :2],
                           pos_m[:, r_toe, :2] - pos_m[:, r_ankle, :2]])
    return Heading(float(np.linalg.norm(disp) / duration), float(_direction_deg(disp)),
                   _circ_mean(_direction_deg(forward)), _circ_mean(_direction_deg(feet)))
