"""BVH reading: every shared clip, FK against an independent scipy reference, malformed input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hmimic.errors import InputFileError
from hmimic.io.bvh import parse_bvh_text, read_bvh
from hmimic.skeleton.tree import UNITS_M, Y_UP_TO_Z_UP, forward_kinematics, skeleton_from_bvh

# (joints without End Sites, frames, fps, unit) as documented in shared/data/mocap/SOURCES.md
EXPECTED = {
    "cmu_02_01_walk.bvh": (31, 344, 120, "cmu"),
    "cmu_131_01_start_walk_stop.bvh": (31, 994, 120, "cmu"),
    "cmu_136_10_crouch_walk.bvh": (31, 42, 30, "cmu"),
    "cmu_16_36_run_daz.bvh": (43, 190, 120, "cm"),
    "mass_run.bvh": (37, 66, 120, "cm"),
    "sfu_0005_Walking001.bvh": (25, 270, 120, "inch"),
}


def test_every_shared_clip_parses(clips):
    assert {c.name for c in clips} >= set(EXPECTED)
    for path in clips:
        if path.name not in EXPECTED:
            continue
        joints, frames, fps, unit = EXPECTED[path.name]
        clip = read_bvh(path)
        assert len(clip.joint_names) == joints, path.name
        assert clip.num_frames == frames
        assert clip.fps == pytest.approx(fps, rel=1e-3)
        _, _, info = skeleton_from_bvh(clip)
        assert info.unit == unit and info.detected
        last = np.array(path.read_text().strip().splitlines()[-1].split(), dtype=float)
        np.testing.assert_array_equal(clip.motion[-1], last)


def _reference_fk(clip, frame: int, scale: float):
    """Joint-by-joint composition with scipy, in file axes, then mapped to Z-up metres."""
    world_rot, world_pos = {}, {}
    for j, joint in enumerate(clip.joints):
        vals = dict(zip(joint.channels, clip.motion[frame, joint.channel_start:
                                                    joint.channel_start + len(joint.channels)],
                        strict=True))
        offset = np.array(joint.offset, dtype=float)
        for axis, c in enumerate(("Xposition", "Yposition", "Zposition")):
            if c in vals:
                offset[axis] = vals[c]
        rch = [c for c in joint.channels if c.endswith("rotation")]
        local = Rotation.identity()
        if rch:
            local = Rotation.from_euler("".join(c[0] for c in rch), [vals[c] for c in rch],
                                        degrees=True)
        if joint.parent < 0:
            world_rot[j], world_pos[j] = local, offset
        else:
            pr = world_rot[joint.parent]
            world_rot[j] = pr * local
            world_pos[j] = world_pos[joint.parent] + pr.apply(offset)
    pos = np.stack([world_pos[j] for j in range(len(clip.joints))]) * scale
    return pos @ Y_UP_TO_Z_UP.T


def test_fk_matches_scipy_reference_on_real_clips(clips):
    for path in clips:
        clip = read_bvh(path)
        skel, motion, info = skeleton_from_bvh(clip)
        _, pos = forward_kinematics(skel.parents, motion.local_rot, motion.local_pos_m)
        for frame in (0, clip.num_frames // 2, clip.num_frames - 1):
            ref = _reference_fk(clip, frame, UNITS_M[info.unit])
            np.testing.assert_allclose(pos[frame], ref, atol=1e-9, err_msg=path.name)


def test_unit_override_scales_lengths(walk_bvh):
    clip = read_bvh(walk_bvh)
    a, _, _ = skeleton_from_bvh(clip)
    b, _, info = skeleton_from_bvh(clip, unit="cm")
    assert not info.detected
    np.testing.assert_allclose(b.offsets_m, a.offsets_m * 0.01 / UNITS_M["cmu"])


def test_leaf_joint_without_end_site_and_mixed_orders(data_dir):
    sfu = read_bvh(data_dir / "mocap/sfu_0005_Walking001.bvh")
    leaf = sfu.joints[sfu.index("L_Wrist_End")]
    assert leaf.channels and not leaf.is_end_site
    cmu = read_bvh(data_dir / "mocap/cmu_131_01_start_walk_stop.bvh")
    orders = {"".join(c[0] for c in j.channels if c.endswith("rotation")) for j in cmu.joints}
    assert {"ZYX", "ZXY"} <= orders


# ---------------------------------------------------------------- malformed input
def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines()


def _frames_line(lines: list[str]) -> int:
    return next(i for i, ln in enumerate(lines) if ln.startswith("Frames:"))


def malformed_cases(walk: Path) -> dict[str, tuple[str, str, int | None]]:
    """name -> (text, expected message fragment, expected 1-based line or None)."""
    L = _lines(walk)
    fl = _frames_line(L)
    first_row = fl + 2
    cases = {}
    cases["truncated_hierarchy"] = ("\n".join(L[:100]), "unexpected end of file", None)
    cases["truncated_motion"] = ("\n".join(L[: first_row + 10]), "Frames: says 344", None)
    bad = list(L)
    bad[4] = bad[4].replace("CHANNELS 6", "CHANNELS 5")
    cases["wrong_channel_count"] = ("\n".join(bad), "declares 5 channels but lists 6", 5)
    bad = list(L)
    bad[fl] = "Frames: 349"
    cases["frames_count_mismatch"] = ("\n".join(bad), "Frames: says 349", fl + 1)
    bad = list(L)
    vals = bad[first_row + 3].split()
    vals[10] = "abc"
    bad[first_row + 3] = " ".join(vals)
    cases["non_numeric"] = ("\n".join(bad), "non-numeric", first_row + 4)
    bad = list(L)
    vals = bad[first_row + 7].split()
    vals[5] = "nan"
    bad[first_row + 7] = " ".join(vals)
    cases["nan_value"] = ("\n".join(bad), "non-finite", first_row + 8)
    bad = list(L)
    bad[8] = bad[8].replace("Yrotation", "Wrotation")
    cases["unknown_channel"] = ("\n".join(bad), "unknown channel 'Wrotation'", 9)
    cases["empty_motion"] = ("\n".join(L[:fl] + ["Frames: 0", L[fl + 1]]), "empty MOTION", None)
    bad = list(L)
    bad[first_row + 2] = " ".join(bad[first_row + 2].split()[:-1])
    cases["short_row"] = ("\n".join(bad), "row has 95 values", first_row + 3)
    bad = list(L)
    del bad[5]  # 'JOINT LHipJoint' line: its block then hangs off the root
    cases["missing_joint_keyword"] = ("\n".join(bad), "expected JOINT, End Site or '}'", 6)
    cases["not_bvh"] = ("hello world\n", "does not start with HIERARCHY", 1)
    cases["empty_file"] = ("", "unexpected end of file", None)
    return cases


def test_malformed_cases_name_file_and_line(walk_bvh):
    for name, (text, fragment, line) in malformed_cases(walk_bvh).items():
        with pytest.raises(InputFileError) as exc:
            parse_bvh_text(text, f"{name}.bvh")
        msg = str(exc.value)
        assert fragment in msg, (name, msg)
        assert msg.startswith(f"{name}.bvh"), msg
        if line is not None:
            assert exc.value.line == line, (name, msg)
        assert "\n" not in msg


def test_read_bvh_missing_and_binary(tmp_path):
    with pytest.raises(InputFileError, match="file not found"):
        read_bvh(tmp_path / "nope.bvh")
    p = tmp_path / "bin.bvh"
    p.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InputFileError, match="not a text file"):
        read_bvh(p)
