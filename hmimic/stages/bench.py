"""Benchmarks of the stages, each printed next to the limit it is measured against."""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from hmimic.io.bvh import read_bvh
from hmimic.skeleton.tree import forward_kinematics, skeleton_from_bvh


def best_of(fn: Callable[[], Any], repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _motion_text(path: Path) -> str:
    text = path.read_text()
    return text[text.index("Frame Time:"):].split("\n", 1)[1]


def _float_parse(text: str) -> np.ndarray:
    return np.array(text.split(), dtype=np.float64)


def bench_bvh(clips: list[Path], repeat: int = 5) -> list[dict[str, Any]]:
    """Per clip: BVH parse and vectorised FK throughput; the limit for parsing is numpy's own
    float parsing of the same MOTION text (what any parser of these numbers must do)."""
    rows = []
    for path in clips:
        clip = read_bvh(path)
        skel, motion, _ = skeleton_from_bvh(clip)
        text = _motion_text(path)
        t_parse = best_of(functools.partial(read_bvh, path), repeat)
        t_raw = best_of(functools.partial(_float_parse, text), repeat)
        t_fk = best_of(functools.partial(forward_kinematics, skel.parents, motion.local_rot,
                                         motion.local_pos_m), repeat)
        f, j = clip.num_frames, len(clip.joints)
        rows.append({"clip": path.name, "frames": f, "joints": j,
                     "parse_frames_per_s": f / t_parse, "numpy_float_parse_frames_per_s": f / t_raw,
                     "parse_ratio": t_raw / t_parse, "fk_frames_per_s": f / t_fk,
                     "fk_joint_transforms_per_s": f * j / t_fk})
    return rows
