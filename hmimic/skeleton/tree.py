"""Kinematic trees of human skeletons, unit and axis conversion, vectorised forward kinematics.

World frame of the project: Z up, metres. BVH files are usually Y up; `Y_UP_TO_Z_UP` maps a
BVH vector (x, y, z) to (z, x, y), so a skeleton facing +Z in the file faces +X in the world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hmimic.errors import ConfigError, UnknownNameError
from hmimic.skeleton.bvh_data import BvhClip
from hmimic.skeleton.rotations import axis_rotation, euler_to_matrix

Array = NDArray[np.float64]

#: Length of one file unit in metres, by unit name. "cmu" is the CMU/cgspeed conversion unit,
#: (1/0.45) inch = 0.05644 m.
UNITS_M: dict[str, float] = {"m": 1.0, "cm": 0.01, "inch": 0.0254, "cmu": 0.0254 / 0.45}

#: Rotation that takes Y-up file axes to the project's Z-up world axes.
Y_UP_TO_Z_UP = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

#: The height a human skeleton is assumed to have when guessing its unit [m].
TYPICAL_HEIGHT_M = 1.7


@dataclass(frozen=True)
class Skeleton:
    """A kinematic tree: joints in topological order (a parent precedes its children)."""

    names: tuple[str, ...]
    parents: NDArray[np.int64]  # (J,), -1 for the root
    offsets_m: Array  # (J, 3) rest offset from the parent joint, parent frame, world axes [m]
    is_end_site: NDArray[np.bool_]  # (J,)

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise UnknownNameError("joint", name, self.joint_names) from None

    @property
    def joint_names(self) -> list[str]:
        return [n for n, e in zip(self.names, self.is_end_site, strict=True) if not e]

    def ancestors(self, j: int) -> list[int]:
        """Joint indices from j's parent up to the root."""
        out = []
        p = int(self.parents[j])
        while p >= 0:
            out.append(p)
            p = int(self.parents[p])
        return out

    def rest_positions_m(self) -> Array:
        """World positions of every joint in the rest pose (all rotations identity) [m]."""
        pos = np.zeros_like(self.offsets_m)
        for j, p in enumerate(self.parents):
            pos[j] = self.offsets_m[j] + (pos[p] if p >= 0 else 0.0)
        return pos


@dataclass(frozen=True)
class Motion:
    """Local joint motion of a skeleton over frames, in world axes and metres."""

    skeleton: Skeleton
    fps: float
    local_rot: Array  # (F, J, 3, 3) rotation of joint j relative to its parent
    local_pos_m: Array  # (F, J, 3) translation of joint j in its parent's frame [m]

    @property
    def num_frames(self) -> int:
        return int(self.local_rot.shape[0])


@dataclass(frozen=True)
class UnitInfo:
    unit: str
    metres_per_unit: float
    rest_extent_units: float  # largest side of the rest pose's bounding box, file units
    detected: bool


def detect_unit(extent_units: float) -> str:
    """Pick the unit whose conversion makes the rest pose closest to a human's height."""
    if extent_units <= 0:
        raise ConfigError("cannot detect the unit of a skeleton with zero size")
    err = {u: abs(np.log(extent_units * m / TYPICAL_HEIGHT_M)) for u, m in UNITS_M.items()}
    return min(err, key=err.__getitem__)


def skeleton_from_bvh(clip: BvhClip, unit: str | None = None, up: str = "y") -> tuple[
        Skeleton, Motion, UnitInfo]:
    """Convert a parsed BVH clip to the Z-up metric world; unit None auto-detects."""
    if up not in ("y", "z"):
        raise ConfigError(f"up: expected 'y' or 'z', got {up!r}")
    axes = Y_UP_TO_Z_UP if up == "y" else np.eye(3)
    offsets = np.array([j.offset for j in clip.joints], dtype=np.float64)
    parents = np.array([j.parent for j in clip.joints], dtype=np.int64)
    rest = np.zeros_like(offsets)
    for j, p in enumerate(parents):
        rest[j] = offsets[j] + (rest[p] if p >= 0 else 0.0)
    extent = float(np.max(rest.max(axis=0) - rest.min(axis=0)))
    if unit is None:
        unit_name, detected = detect_unit(extent), True
    elif unit in UNITS_M:
        unit_name, detected = unit, False
    else:
        raise ConfigError(f"unit: expected one of {', '.join(UNITS_M)}, got {unit!r}")
    scale = UNITS_M[unit_name]
    skel = Skeleton(
        names=tuple(j.name for j in clip.joints),
        parents=parents,
        offsets_m=offsets @ axes.T * scale,
        is_end_site=np.array([j.is_end_site for j in clip.joints]),
    )
    local_rot, local_pos = _local_transforms(clip, offsets)
    local_rot = axes @ local_rot @ axes.T
    local_pos = local_pos @ axes.T * scale
    motion = Motion(skel, clip.fps, local_rot, local_pos)
    return skel, motion, UnitInfo(unit_name, scale, extent, detected)


def _local_transforms(clip: BvhClip, offsets: Array) -> tuple[Array, Array]:
    """Per-frame local rotations and translations in file axes and units."""
    f, n = clip.num_frames, len(clip.joints)
    rot = np.broadcast_to(np.eye(3), (f, n, 3, 3)).copy()
    pos = np.broadcast_to(offsets, (f, n, 3)).copy()
    for j, joint in enumerate(clip.joints):
        cols = {c: joint.channel_start + k for k, c in enumerate(joint.channels)}
        for axis, c in enumerate(("Xposition", "Yposition", "Zposition")):
            if c in cols:  # position channels replace the offset on that axis
                pos[:, j, axis] = clip.motion[:, cols[c]]
        rch = [c for c in joint.channels if c.endswith("rotation")]
        if rch:
            order = "".join(c[0] for c in rch)
            ang = np.deg2rad(clip.motion[:, [cols[c] for c in rch]])
            rot[:, j] = _euler_any(ang, order)
    return rot, pos


def _euler_any(angles_rad: Array, order: str) -> Array:
    """Euler angles for 1-3 rotation channels in the given axis order."""
    if len(order) == 3:
        return euler_to_matrix(angles_rad, order)
    out = np.broadcast_to(np.eye(3), angles_rad.shape[:-1] + (3, 3)).copy()
    for k, ax in enumerate(order):
        out = out @ axis_rotation(ax, angles_rad[..., k])
    return out


def forward_kinematics(parents: NDArray[np.int64], local_rot: Array,
                       local_pos_m: Array) -> tuple[Array, Array]:
    """World rotations (F, J, 3, 3) and positions (F, J, 3) of every joint, all frames at once.

    The root's local transform is its world transform; parents must precede children.
    """
    rot = np.empty_like(local_rot)
    pos = np.empty_like(local_pos_m)
    for j, p in enumerate(parents):
        if p < 0:
            rot[:, j], pos[:, j] = local_rot[:, j], local_pos_m[:, j]
        else:
            rot[:, j] = rot[:, p] @ local_rot[:, j]
            pos[:, j] = pos[:, p] + np.einsum("fab,fb->fa", rot[:, p], local_pos_m[:, j])
    return rot, pos
