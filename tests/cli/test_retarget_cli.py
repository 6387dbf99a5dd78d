"""End-to-end `hmimic retarget` on the short crouch-walk clip: Parquet schema, hard limits on
the stored output, skip of unchanged inputs, index, bad inputs."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.io.clip_artifact import as_array, joint_columns, read_clip

runner = CliRunner()


def test_retarget_crouch_walk_end_to_end(data_dir, urdf, robot, tmp_path):
    clip = data_dir / "mocap/cmu_136_10_crouch_walk.bvh"
    out, summ = tmp_path / "rt", tmp_path / "s.json"
    res = runner.invoke(app, ["retarget", str(clip), "--robot", str(urdf), "-o", str(out),
                              "--summary", str(summ)])
    assert res.exit_code == 0, res.output
    rep = json.loads(summ.read_text())[0]
    for key in ("clip", "frames", "fps", "key_joint_err_mean_m", "key_joint_err_max_m",
                "ee_pos_err_mean_m", "ee_rot_err_mean_rad", "joint_limit_violations",
                "joint_vel_limit_violations", "foot_skate_mean_m_s", "penetration_max_m",
                "jerk_before", "jerk_after", "solver_failures", "solve_frames_per_s", "flagged"):
        assert key in rep, key
    df, info = read_clip(out / "cmu_136_10_crouch_walk.parquet")
    assert info["schema"] == {"name": "hmimic.clip", "version": 2}
    assert info["robot"]["spec"]["name"] == "JAXON_JVRC"
    assert info["quaternion_order"] == "wxyz" and len(info["meta"]["inputs"]["bvh"]["sha256"]) == 64
    plain = pd.read_parquet(out / "cmu_136_10_crouch_walk.parquet")
    assert list(plain.columns) == list(df.columns) and len(df) == rep["frames"]
    names = joint_columns(df)
    assert names == list(robot.actuated_joints)
    q = as_array(df, "q_", "_rad", names)
    assert np.all(q >= robot.q_lower - 1e-12) and np.all(q <= robot.q_upper + 1e-12)
    dt = np.diff(df["time_s"].to_numpy())
    np.testing.assert_allclose(dt, 1 / 50, rtol=1e-9)
    assert np.all(np.abs(np.diff(q, axis=0)) / dt[:, None] <= robot.v_max * (1 + 1e-9))
    quat = df[[f"root_quat_{a}" for a in "wxyz"]].to_numpy()
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-9)
    # the crouch walk is flagged for JAXON (key-joint error): no index of a stand clip alone
    assert rep["flagged"] and not (out / "index.json").exists()
    assert "no dataset index written: it would hold no motion clip" in res.output
    kept = runner.invoke(app, ["retarget", str(clip), "--robot", str(urdf), "-o", str(out),
                               "--keep-flagged"])
    assert kept.exit_code == 0, kept.output
    index = json.loads((out / "index.json").read_text())
    assert index["label_probabilities"] == {"stand": 0.15 / 0.35, "squat_walk": 0.2 / 0.35}
    assert index["dropped_labels"] == ["run", "walk"]
    assert "no clip for label(s) run, walk" in kept.output.replace("\n", " ")
    assert "stand" in [c["label"] for c in index["clips"]]
    assert (out / "cmu_136_10_crouch_walk.png").is_file()
    stand, _ = read_clip(out / "stand.parquet")
    assert len(stand) == int(round(5.1 * 50)) + 1 and stand["contact_left"].all()
    assert list(stand.columns) == list(df.columns)
    qs = as_array(stand, "q_", "_rad", names)
    assert np.ptp(qs, axis=0).max() == 0.0
    again = runner.invoke(app, ["retarget", str(clip), "--robot", str(urdf), "-o", str(out),
                                "--summary", str(summ)])
    assert again.exit_code == 0 and json.loads(summ.read_text())[0].get("skipped") is True


def test_retarget_bad_inputs(data_dir, urdf, tmp_path):
    nan = tmp_path / "nan.bvh"
    lines = (data_dir / "mocap/cmu_136_10_crouch_walk.bvh").read_text().splitlines()
    vals = lines[190].split()
    vals[3] = "nan"
    lines[190] = " ".join(vals)
    nan.write_text("\n".join(lines) + "\n")
    out = tmp_path / "rt"
    res = runner.invoke(app, ["retarget", str(nan), "--robot", str(urdf), "-o", str(out)])
    assert res.exit_code == 2 and "non-finite" in res.output
    assert not (out / "nan.parquet").exists()
    res = runner.invoke(app, ["retarget", str(data_dir / "mocap/mass_run.bvh"), "--robot",
                              str(urdf), "-o", str(out), "--set", "solver=snopt"])
    assert res.exit_code == 2 and "solver" in res.output


def test_a_bad_clip_in_a_parallel_retarget_is_named(data_dir, tmp_path):
    """Errors raised in a worker process reach the parent intact (they pickle): one line
    naming the bad file, exit 2, and no temporary files left."""
    import pickle

    from hmimic.errors import InputFileError, UnknownNameError

    e = pickle.loads(pickle.dumps(InputFileError("x.bvh", "broken", 3)))
    assert str(e) == "x.bvh:3: broken" and e.line == 3
    u = pickle.loads(pickle.dumps(UnknownNameError("joint", "J", ["A", "B"], "w")))
    assert str(u) == "w: unknown joint 'J'; valid names: A, B"
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition\n")
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["retarget", str(data_dir / "mocap/cmu_136_10_crouch_walk.bvh"),
                                   str(bad), "--jobs", "2", "-o", str(out),
                                   "--stand-seconds", "0", "--set", "filmstrip=false"])
    assert res.exit_code == 2
    assert "bad.bvh:5: CHANNELS declares 6 channels but lists 1" in res.output
    assert "Traceback" not in res.output
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]
    # every input is checked before the first is written: the good clip left nothing either
    assert not out.exists() or not any(out.iterdir()), sorted(out.iterdir())
