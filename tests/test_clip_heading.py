"""Travel against facing for every staged clip (hmimic.skeleton.heading): the forward walks and
runs travel the way they face; CMU 143_41 "sneak" travels about 80 deg off it (labelled
`sidestep` in hmimic/data/clips.yaml, out of the forward-walk mix)."""

from __future__ import annotations

import numpy as np
import pytest

from hmimic.io.bvh import read_bvh
from hmimic.io.package_data import package_yaml
from hmimic.skeleton.families import detect_family, families_from_mapping
from hmimic.skeleton.heading import clip_heading
from hmimic.skeleton.tree import forward_kinematics, skeleton_from_bvh


def _heading(path):
    skel, motion, _ = skeleton_from_bvh(read_bvh(path))
    fam = detect_family(skel.names, families_from_mapping(package_yaml("families.yaml")))
    assert fam is not None, path.name
    _, pos = forward_kinematics(skel.parents, motion.local_rot, motion.local_pos_m)
    r = {k: skel.names.index(v) for k, v in fam.roles.items()}
    return clip_heading(pos, motion.fps, 0, r["l_hip"], r["r_hip"], r["l_ankle"], r["l_toe"],
                        r["r_ankle"], r["r_toe"])


def test_hand_made_sidestep_and_forward_walk() -> None:
    """Hips along y, toes along +x: travelling +x is forward, travelling +y is sideways."""
    f = 11
    pos = np.zeros((f, 7, 3))
    pos[:, 1, 1], pos[:, 2, 1] = 0.1, -0.1  # left hip at +y: facing +x
    pos[:, 4, 0] = pos[:, 6, 0] = 0.2  # toes ahead of the ankles
    for axis, off in ((0, 0.0), (1, 90.0)):
        p = pos.copy()
        p[:, :, axis] += np.linspace(0, 1, f)[:, None]
        h = clip_heading(p, 10.0, 0, 1, 2, 3, 4, 5, 6)
        assert h.speed_m_s == pytest.approx(1.0)
        assert h.hips_deg == pytest.approx(0.0, abs=1e-9)
        assert h.feet_deg == pytest.approx(0.0, abs=1e-9)
        assert h.travel_vs_facing_deg == pytest.approx(off, abs=1e-9)


def test_sidestep_clips_move_sideways_the_others_forward(data_dir, clips) -> None:
    """Every staged clip the manifest labels: `sidestep` ones travel 60-120 deg off their
    facing (the hip and toe cues agreeing within 20 deg), every other label within 25 deg."""
    labels = package_yaml("clips.yaml")["labels"]
    seen = set()
    for path in clips:
        if path.stem not in labels:
            continue  # a clip the manifest does not know yet
        h = _heading(path)
        seen.add(labels[path.stem])
        if labels[path.stem] == "sidestep":
            assert 60.0 < h.travel_vs_facing_deg < 120.0, path.stem
            assert abs((h.hips_deg - h.feet_deg + 180) % 360 - 180) < 20.0, path.stem
        else:
            assert h.travel_vs_facing_deg < 25.0, (path.stem, h)
    assert {"walk", "sidestep"} <= seen
