"""`hmimic robot export`, `hmimic replay`, `hmimic bench sim` through the CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import mujoco
import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.sim.model import SENSORS

runner = CliRunner()


def test_export_writes_a_loadable_mjcf(urdf, tmp_path):
    out = tmp_path / "jaxon.xml"
    res = runner.invoke(app, ["robot", "export", str(urdf), "-o", str(out)])
    assert res.exit_code == 0, res.output
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 31
    assert [m.sensor(i).name for i in range(m.nsensor)] == [n for n, _ in SENSORS]
    assert m.nsensordata == sum(w for _, w in SENSORS)


def test_replay_kinematic_and_physics(urdf, retargeted, tmp_path):
    clip = retargeted.parent / "cmu_02_01_walk.parquet"
    res = runner.invoke(app, ["replay", str(clip), "--robot", str(urdf)])
    assert res.exit_code == 0 and "played kinematically" in res.output
    summ = tmp_path / "r.json"
    res = runner.invoke(app, ["replay", str(clip), "--robot", str(urdf), "--physics",
                              "--hold-base", "--summary", str(summ)])
    assert res.exit_code == 0, res.output
    rep = json.loads(summ.read_text())
    assert rep["finite"] and rep["joint_err_mean_rad"] < 0.06
    bad = runner.invoke(app, ["replay", str(tmp_path / "none.parquet"), "--robot", str(urdf)])
    assert bad.exit_code == 2 and "file not found" in bad.output


def test_replay_video(urdf, retargeted, tmp_path):
    clip = retargeted.parent / "cmu_136_10_crouch_walk.parquet"
    out = tmp_path / "crouch.mp4"
    # no MUJOCO_GL and no display: hmimic picks offscreen EGL itself (no GLFW warnings)
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, "-m", "hmimic.cli.main", "replay", str(clip),
                           "--robot", str(urdf), "--video", str(out)], capture_output=True,
                          text=True, env=env, timeout=120)
    if proc.returncode == 2 and "rendering unavailable" in proc.stderr:
        pytest.skip("no offscreen GL on this machine: " + proc.stderr.strip())
    assert proc.returncode == 0, proc.stderr
    assert "GLFW" not in proc.stderr
    assert out.stat().st_size > 10_000


def test_bench_sim_summary(urdf, tmp_path):
    summ = tmp_path / "b.json"
    res = runner.invoke(app, ["bench", "sim", "--envs", "8", "--seconds", "0.3", "--robot",
                              str(urdf), "--summary", str(summ)])
    assert res.exit_code == 0, res.output
    s = json.loads(summ.read_text())
    assert {"env_steps_per_s", "raw_policy_steps_per_s", "ratio"} <= set(s)
    assert s["env_steps_per_s"] > 0 and 0 < s["ratio"] < 2


def test_bench_sim_randomized_reports_the_same_physics_limit(urdf, tmp_path):
    summ = tmp_path / "b.json"
    res = runner.invoke(app, ["bench", "sim", "--envs", "8", "--seconds", "0.5", "--robot",
                              str(urdf), "--randomize", "--pool", "2", "--summary", str(summ)])
    assert res.exit_code == 0, res.output
    s = json.loads(summ.read_text())
    assert s["rounds"] == 5 and all(len(v) == 5 for v in s["rates_per_round"].values())
    assert 0 < s["ratio_same_physics"] < 2 and s["raw_same_physics_steps_per_s"] > 0


def test_bench_train_interleaves_rounds(urdf, retargeted, tmp_path):
    summ = tmp_path / "t.json"
    res = runner.invoke(app, ["bench", "train", "--index", str(retargeted), "--envs", "4",
                              "--iterations", "1", "--rounds", "2", "--summary", str(summ)])
    assert res.exit_code == 0, res.output
    s = json.loads(summ.read_text())
    assert len(s["ratios"]) == 2 and s["ratio"] > 0 and s["num_envs"] == 4
    assert s["randomization"]["pushes"] is True  # the demo preset's env, not a bare one
