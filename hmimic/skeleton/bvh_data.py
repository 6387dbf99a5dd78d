"""The parsed BVH hierarchy and motion, as the reader (hmimic.io.bvh) returns them: values as in
the file (file units, file axes, degrees)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class BvhJoint:
    """One node of the BVH hierarchy. End Sites are nodes with no channels."""

    name: str
    parent: int  # index into BvhClip.joints, -1 for the root
    offset: tuple[float, float, float]  # file units, file axes
    channels: tuple[str, ...]
    channel_start: int  # first column of this joint in BvhClip.motion
    line: int  # 1-based line of the ROOT/JOINT/End Site keyword
    is_end_site: bool = False


@dataclass(frozen=True)
class BvhClip:
    """A parsed BVH file: hierarchy plus motion (frames x channels, file units and degrees)."""

    path: str
    joints: tuple[BvhJoint, ...]
    frame_time_s: float
    motion: NDArray[np.float64] = field(repr=False)

    @property
    def num_frames(self) -> int:
        return int(self.motion.shape[0])

    @property
    def fps(self) -> float:
        return 1.0 / self.frame_time_s

    @property
    def joint_lines(self) -> dict[str, int]:
        """Joint (and End Site) name -> the line of its keyword in the file."""
        return {j.name: j.line for j in self.joints}

    @property
    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints if not j.is_end_site]

    def index(self, name: str) -> int:
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        raise KeyError(name)
