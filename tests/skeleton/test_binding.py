"""Primitive-skeleton binding on every shared clip, against independent recomputation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from hmimic.errors import ConfigError, UnknownNameError
from hmimic.io.binding_artifact import load_binding
from hmimic.io.bvh import read_bvh
from hmimic.robot.kinematics import fk_frames, tree_from_robot
from hmimic.skeleton.binding import scaled_primitive
from hmimic.skeleton.tree import skeleton_from_bvh
from hmimic.stages._robot import resolve_robot
from hmimic.stages.bind import BindConfig, run_bind

FAMILIES = {"cmu_02_01_walk.bvh": "cmu_motionbuilder", "cmu_136_10_crouch_walk.bvh":
            "cmu_motionbuilder", "cmu_131_01_start_walk_stop.bvh": "cmu_3dsmax",
            "cmu_16_36_run_daz.bvh": "cmu_daz", "mass_run.bvh": "mass_character1",
            "sfu_0005_Walking001.bvh": "sfu"}


@pytest.fixture(scope="module")
def bound(clips, urdf, tmp_path_factory):
    out = tmp_path_factory.mktemp("bind")
    return {c.name: run_bind(c, resolve_robot(urdf), out / f"{c.stem}.binding.json",
                             BindConfig(plot=False)) for c in clips}


def test_every_clip_binds_with_its_family_default(bound):
    for name, fam in FAMILIES.items():
        res = bound[name]
        assert res.family == fam
        assert len(res.binding.key_joints) == 18 and len(res.binding.bones) == 17
        assert [e.name for e in res.binding.end_effectors] == [
            "l_wrist", "r_wrist", "l_ankle", "r_ankle", "head"]
        assert 0.8 < res.binding.leg_ratio < 1.1


def test_ratios_recomputed_from_offsets_and_pinocchio(bound, clips, robot):
    """s_k = |robot bone| / |source bone| with both lengths computed independently here."""
    for path in clips:
        res = bound[path.name]
        clip = read_bvh(path)
        skel, _, info = skeleton_from_bvh(clip)
        raw = np.array([j.offset for j in clip.joints]) * info.metres_per_unit
        rest = {}
        for j, joint in enumerate(clip.joints):  # plain sum of offsets, file axes
            rest[joint.name] = raw[j] + (rest[clip.joints[joint.parent].name]
                                         if joint.parent >= 0 else 0)
        frames = [k.robot for k in res.binding.key_joints]
        _, rpos = robot.frame_poses(robot.nominal_q, frames)
        for b in res.binding.bones:
            p, c = res.binding.key_joints[b.parent], res.binding.key_joints[b.child]
            ls = np.linalg.norm(rest[c.source] - rest[p.source])
            lr = np.linalg.norm(rpos[b.child] - rpos[b.parent])
            assert b.ratio == pytest.approx(lr / ls, rel=1e-9), (path.name, b.name)


def test_robot_leg_bones_do_not_depend_on_the_configuration(bound, robot):
    """Key frames sit on joint axes, so thigh, shin and upper-arm lengths hold in any pose."""
    res = bound["cmu_02_01_walk.bvh"]
    frames = [k.robot for k in res.binding.key_joints]
    tree = tree_from_robot(robot, frames)
    q = np.random.default_rng(3).uniform(robot.q_lower, robot.q_upper, size=(20, 31))
    _, pos = fk_frames(tree, q)
    for b in res.binding.bones:
        if b.name.split("->")[1].split("_")[-1] in ("knee", "ankle", "elbow"):
            lengths = np.linalg.norm(pos[:, b.child] - pos[:, b.parent], axis=1)
            np.testing.assert_allclose(lengths, b.robot_length_m, atol=1e-9, err_msg=b.name)


def test_scaled_rest_primitive_has_robot_bone_lengths(bound, clips):
    for path in clips:
        res = bound[path.name]
        skel, _, _ = skeleton_from_bvh(read_bvh(path))
        rest = skel.rest_positions_m()
        src = np.stack([rest[skel.index(k.source)] for k in res.binding.key_joints])[None]
        prim = scaled_primitive(res.binding, src, np.zeros((1, 3)))[0]
        for b in res.binding.bones:
            got = np.linalg.norm(prim[b.child] - prim[b.parent])
            assert got == pytest.approx(b.robot_length_m, rel=1e-9)


def test_facing_turns_every_source_to_face_plus_x(bound, clips):
    for path in clips:
        res = bound[path.name]
        skel, _, _ = skeleton_from_bvh(read_bvh(path))
        rest = skel.rest_positions_m() @ res.binding.facing_rot.T
        keys = {k.role: k.source for k in res.binding.key_joints}
        left = rest[skel.index(keys["l_hip"])] - rest[skel.index(keys["r_hip"])]
        assert left[1] > 0 and abs(left[0]) < 1e-9
        toe = rest[skel.index(keys["l_toe"])] - rest[skel.index(keys["l_ankle"])]
        assert toe[0] > 0, path.name  # toes point forward


def test_end_effector_offsets_reproduce_robot_rest_pose(bound, robot):
    """At the source rest pose the pose goal equals the robot's rest frame after aligning the
    anchor bone: R_facing @ I @ rot_offset = R_align @ R_robot_rest; feet and head need no
    alignment (both rest poses have vertical shins and necks)."""
    res = bound["sfu_0005_Walking001.bvh"]
    for e in res.binding.end_effectors:
        goal = res.binding.facing_rot @ e.rot_offset
        rot, _ = robot.frame_poses(robot.nominal_q, [e.robot_frame])
        np.testing.assert_allclose(goal @ goal.T, np.eye(3), atol=1e-12)
        if e.name in ("l_ankle", "r_ankle", "head"):
            assert np.degrees(np.arccos(np.clip((np.trace(goal.T @ rot[0]) - 1) / 2, -1, 1))) < 12
    sole = next(e for e in res.binding.end_effectors if e.name == "l_ankle")
    np.testing.assert_allclose(sole.offset_m, [0.0, 0.0, -0.136], atol=1e-9)


def test_artifact_round_trip_and_metadata(bound):
    res = bound["mass_run.bvh"]
    b, art = load_binding(res.output)
    assert art["schema"] == {"name": "hmimic.binding", "version": 2}
    meta = art["meta"]
    assert meta["hmimic_version"] and set(meta["inputs"]) == {"bvh", "robot_model"}
    assert art["robot"]["record"]["spec"]["name"] == "JAXON_JVRC"
    assert len(art["robot"]["record"]["spec"]["actuated_joints"]) == 31
    assert art["source"]["up"] == "y"
    assert len(meta["inputs"]["bvh"]["sha256"]) == 64
    assert meta["config"]["unit"] == "cm"
    for x, y in zip(b.bones, res.binding.bones, strict=True):
        assert x.ratio == y.ratio
    np.testing.assert_array_equal(b.end_effectors[0].rot_offset,
                                  res.binding.end_effectors[0].rot_offset)


def _write(tmp: Path, obj) -> Path:
    p = tmp / "map.yaml"
    p.write_text(yaml.safe_dump(obj))
    return p


def test_user_map_replace_extend_and_errors(walk_bvh, urdf, tmp_path):
    out = tmp_path / "b.json"
    small = {"key_joints": [["Hips", "BODY"], ["LeftUpLeg", "LLEG_JOINT2"],
                            ["LeftLeg", "LLEG_JOINT3"], ["LeftFoot", "LLEG_JOINT4"]],
             "end_effectors": [{"name": "foot", "source": "LeftFoot", "robot": "L_SOLE"}]}
    res = run_bind(walk_bvh, resolve_robot(urdf), out, BindConfig(plot=False,
                                                   binding_map=str(_write(tmp_path, small))))
    assert [k.source for k in res.binding.key_joints] == ["Hips", "LeftUpLeg", "LeftLeg",
                                                          "LeftFoot"]
    ext = {"mode": "extend", "key_joints": [{"source": "LeftToeBase_End", "robot": "L_TOE",
                                             "role": "l_toe"}]}
    res = run_bind(walk_bvh, resolve_robot(urdf), out, BindConfig(plot=False,
                                                   binding_map=str(_write(tmp_path, ext))))
    pairs = [(k.source, k.robot) for k in res.binding.key_joints]
    assert ("LeftToeBase_End", "L_TOE") in pairs and len(pairs) == 18
    assert "LeftToeBase" not in [k.source for k in res.binding.key_joints]
    coincide = {"mode": "extend", "key_joints": [["Neck", "HEAD_JOINT0", "neck"]]}
    with pytest.raises(ConfigError, match="Spine1 -> Neck has zero length"):
        run_bind(walk_bvh, resolve_robot(urdf), out, BindConfig(plot=False,
                                                 binding_map=str(_write(tmp_path, coincide))))
    bad = {"key_joints": [["Hips", "BODY"], ["LeftKnee", "LLEG_JOINT3"]]}
    with pytest.raises(UnknownNameError, match="'LeftKnee'.*valid names: .*LeftLeg"):
        run_bind(walk_bvh, resolve_robot(urdf), out, BindConfig(plot=False,
                                                 binding_map=str(_write(tmp_path, bad))))
    swapped = {"key_joints": [["Hips", "BODY"], ["LeftUpLeg", "LLEG_JOINT3"],
                              ["LeftLeg", "LLEG_JOINT2"], ["LeftFoot", "LARM_JOINT4"]]}
    with pytest.raises(ConfigError, match="disagree on its parent"):
        run_bind(walk_bvh, resolve_robot(urdf), out, BindConfig(plot=False,
                                                 binding_map=str(_write(tmp_path, swapped))))
    with pytest.raises(ConfigError, match="unknown field 'keyjoints'"):
        run_bind(walk_bvh, resolve_robot(urdf), out, BindConfig(plot=False, binding_map=str(
            _write(tmp_path, {"keyjoints": []}))))


def test_unknown_skeleton_needs_a_map(tmp_path, urdf):
    text = ("HIERARCHY\nROOT pelvis\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition"
            " Zrotation Yrotation Xrotation\n JOINT thigh\n {\n  OFFSET 0 -40 0\n  CHANNELS 3 "
            "Zrotation Yrotation Xrotation\n  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\n"
            "MOTION\nFrames: 1\nFrame Time: 0.01\n0 90 0 0 0 0 0 0 0\n")
    p = tmp_path / "odd.bvh"
    p.write_text(text)
    with pytest.raises(ConfigError, match="matches no known family"):
        run_bind(p, resolve_robot(urdf), tmp_path / "o.json", BindConfig(plot=False))
    assert not (tmp_path / "o.json").exists()


def _variant(path: Path, seed: int) -> str:
    """A never-seen skeleton of the same family: every offset scaled by its own random factor,
    25 random frames, another frame time."""
    rng = np.random.default_rng(seed)
    lines = path.read_text().splitlines()
    fl = next(i for i, ln in enumerate(lines) if ln.startswith("Frames:"))
    head = []
    for ln in lines[:fl]:
        if ln.strip().startswith("OFFSET"):
            vals = np.array(ln.split()[1:], dtype=float) * rng.uniform(0.8, 1.2)
            ln = ln[: ln.index("OFFSET")] + "OFFSET " + " ".join(f"{v:.5f}" for v in vals)
        head.append(ln)
    ncols = len(lines[fl + 2].split())
    rows = rng.normal(0.0, 10.0, size=(25, ncols))
    rows[:, :3] = rng.normal(0.0, 1.0, size=(25, 3)) + [0.0, 30.0, 0.0]
    body = [f"Frames: {len(rows)}", "Frame Time: 0.016667"]
    body += [" ".join(f"{v:.4f}" for v in r) for r in rows]
    return "\n".join(head + body) + "\n"


def test_unseen_skeletons_of_each_family_bind(clips, bound, urdf, tmp_path):
    """Every clip in the data directory, whatever its name: a variant with other bone lengths
    and other motion binds to the family of its original (pinned by name where known)."""
    for i, path in enumerate(clips):
        p = tmp_path / f"variant_{path.name}"
        p.write_text(_variant(path, seed=i))
        res = run_bind(p, resolve_robot(urdf), tmp_path / f"{p.stem}.json", BindConfig(plot=False))
        assert res.family == FAMILIES.get(path.name, bound[path.name].family)
        assert res.family == bound[path.name].family
        assert len(res.binding.bones) == 17 and all(b.ratio > 0 for b in res.binding.bones)
