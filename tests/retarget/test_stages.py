"""The retarget stage on several skeleton families at once, with --jobs, and the stand clip."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hmimic.io.clip_artifact import as_array, joint_columns, read_clip
from hmimic.retarget.config import RetargetConfig
from hmimic.robot.kinematics import fk_frames, tree_from_robot
from hmimic.stages._robot import resolve_robot
from hmimic.stages.retarget import retarget_stand, run_retarget


def test_mixed_families_in_parallel_processes(data_dir, urdf, robot, tmp_path):
    clips = [data_dir / "mocap/mass_run.bvh", data_dir / "mocap/cmu_136_10_crouch_walk.bvh"]
    cfg = RetargetConfig(filmstrip=False)
    reports, index = run_retarget(clips, resolve_robot(urdf), tmp_path, cfg, jobs=2,
                                  keep_flagged=True)
    assert [r["clip"] for r in reports] == ["mass_run.bvh", "cmu_136_10_crouch_walk.bvh"]
    for r in reports:
        assert r["joint_limit_violations"] == 0 and r["joint_vel_limit_violations"] == 0
        assert r["solver_failures"] == 0 and r["penetration_max_m"] <= 0.005
        df, info = read_clip(r["output"])
        q = as_array(df, "q_", "_rad", joint_columns(df))
        assert np.all(q >= robot.q_lower) and np.all(q <= robot.q_upper)
    assert index.is_file()


def test_same_inputs_same_output(data_dir, urdf, tmp_path):
    clip = [data_dir / "mocap/cmu_136_10_crouch_walk.bvh"]
    cfg = RetargetConfig(filmstrip=False)
    a, _ = run_retarget(clip, resolve_robot(urdf), tmp_path / "a", cfg)
    b, _ = run_retarget(clip, resolve_robot(urdf), tmp_path / "b", cfg)
    da, _ = read_clip(a[0]["output"])
    db, _ = read_clip(b[0]["output"])
    assert da.equals(db)
    # byte-identical files: the creation time and the solver's speed stay out of the clip
    assert Path(a[0]["output"]).read_bytes() == Path(b[0]["output"]).read_bytes()


def test_paper_weights_preset_is_available_and_worse(data_dir, urdf, tmp_path):
    """The paper's kappa = (1, 1, 0.2) on raw costs lets the displacement term dominate."""
    clip = [data_dir / "mocap/sfu_0005_Walking001.bvh"]
    metric, _ = run_retarget(clip, resolve_robot(urdf), tmp_path / "m",
                             RetargetConfig(filmstrip=False))
    paper, _ = run_retarget(clip, resolve_robot(urdf), tmp_path / "p",
                            RetargetConfig(filmstrip=False, weights="paper"))
    assert paper[0]["key_joint_err_mean_m"] > metric[0]["key_joint_err_mean_m"]
    assert paper[0]["joint_vel_limit_violations"] == 0


def test_stand_clip_is_still_and_on_the_floor(urdf, robot, tmp_path):
    rep = retarget_stand(resolve_robot(urdf), tmp_path / "stand.parquet", RetargetConfig(), 1.0)
    df, _ = read_clip(rep["output"])
    assert len(df) == 51 and rep["joint_limit_violations"] == 0
    q = as_array(df, "q_", "_rad", joint_columns(df))
    np.testing.assert_array_equal(q[0], robot.stand_q())
    tree = tree_from_robot(robot, ["L_SOLE", "R_SOLE"])
    _, pos = fk_frames(tree, q[:1], None, df[["root_pos_x_m", "root_pos_y_m",
                                             "root_pos_z_m"]].to_numpy()[:1])
    assert pos[0, :, 2].min() == pytest.approx(0.0, abs=1e-9)


def test_a_binding_s_unit_and_up_axis_are_used_by_retarget(data_dir, tmp_path):
    """bind --unit / --up decide how retarget reads the clip: a clip bound as metres (it is in
    CMU units of 0.0564 m) is retargeted at that scale, i.e. as a giant."""
    from hmimic.stages._clips import ClipJob, _bvh_units
    from hmimic.stages._robot import resolve_robot
    from hmimic.stages.bind import BindConfig, run_bind

    clip = data_dir / "mocap/cmu_02_01_walk.bvh"
    b = run_bind(clip, None, tmp_path / "m.binding.json", BindConfig(unit="m", up="y",
                                                                     plot=False))
    job = ClipJob(clip, resolve_robot(None), tmp_path / "x.parquet", b.output,
                  RetargetConfig(), True)
    assert _bvh_units(job) == ("m", "y")
    auto = run_bind(clip, None, tmp_path / "a.binding.json", BindConfig(plot=False))
    assert auto.unit.unit == "cmu" and b.binding.leg_ratio < 0.2 * auto.binding.leg_ratio


def test_elbows_flex_and_the_arms_mirror_in_the_walk(retargeted):
    """JAXON's elbow also bends 60 deg backwards; the IK once took that branch for the CMU walk's
    left arm, the upper-arm roll turned +2.19 rad to compensate (mean elbow +0.72 rad). With the
    spec's retarget limits both elbows flex and the two upper-arm rolls are near mirror images."""
    df, _ = read_clip(retargeted.parent / "cmu_02_01_walk.parquet")
    assert df["q_LARM_JOINT4_rad"].max() <= 1e-9 and df["q_RARM_JOINT4_rad"].max() <= 1e-9
    assert df["q_LARM_JOINT4_rad"].mean() < -0.2 and df["q_RARM_JOINT4_rad"].mean() < -0.2
    roll_l, roll_r = df["q_LARM_JOINT3_rad"].mean(), df["q_RARM_JOINT3_rad"].mean()
    assert abs(roll_l + roll_r) < 0.5 and abs(roll_l) < 1.5, (roll_l, roll_r)


def test_run_stances_come_from_the_human_feet(data_dir, urdf, tmp_path):
    """Every run clip of the manifest that the data holds: the contact labels (the human's own
    ankle and toe joints) give the feet stances of 22-45 % of the clip (mean of both; a short
    clip holds one or two stances of a foot) with flight phases between, and the pelvis moves
    without the dips of an unreached foot lock (|a_z| 95th percentile under 20 m/s^2; it was up
    to 31 with the scaled soles' labels)."""
    from hmimic.stages._sim import clip_arrays
    from hmimic.stages.retarget import load_manifest

    labels = load_manifest()["labels"]
    runs = [p for p in sorted((data_dir / "mocap").glob("*.bvh")) if labels.get(p.stem) == "run"]
    assert runs, "no run clip in the data"
    reports, _ = run_retarget(runs[:4], resolve_robot(urdf), tmp_path,
                              RetargetConfig(filmstrip=False), jobs=2, keep_flagged=True)
    for rep in reports:
        df = pd.read_parquet(rep["output"])
        c = df[["contact_left", "contact_right"]].to_numpy().astype(bool)
        assert 0.22 <= c.mean() <= 0.45, rep["clip"]  # the scaled soles' labels: 0.13-0.21
        assert 0.15 <= (~c.any(axis=1)).mean() <= 0.6, rep["clip"]
        z = clip_arrays(Path(rep["output"]), "run").root_pos_m[:, 2]
        acc = np.gradient(np.gradient(z, 0.02), 0.02)
        assert np.percentile(np.abs(acc), 95) < 20.0, rep["clip"]
