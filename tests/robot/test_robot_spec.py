"""The robot spec: bundled JAXON and Unitree G1 specs, `--robot` resolution, sizes that follow
from the joint count, G1's kinematics in pinocchio against MuJoCo's own MJCF loader, and the
checks that keep an artifact made for one robot from being used with another."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.errors import ConfigError, UnknownNameError
from hmimic.robot.spec import observation_dim, style_dim
from hmimic.skeleton.rotations import matrix_to_quat_wxyz
from hmimic.stages._robot import bundled_names, bundled_spec, load_model, resolve_robot


@pytest.fixture(scope="module")
def g1(data_dir):
    return load_model(resolve_robot("g1", data_dir))


def test_bundled_specs_and_sizes(data_dir):
    assert {"jaxon", "g1"} <= set(bundled_names())
    assert (observation_dim(31), style_dim(31)) == (102, 78)
    assert (observation_dim(29), style_dim(29)) == (96, 74)
    jaxon = load_model(resolve_robot(None, data_dir))
    assert jaxon.config.name == "JAXON_JVRC" and jaxon.num_actuated == 31
    # the same robot three ways: bundled name, spec YAML, model file
    by_file = resolve_robot(data_dir / "robots/JAXON_JVRC/JAXON_JVRC.urdf")
    assert by_file.spec == bundled_spec("jaxon")
    with pytest.raises(ConfigError, match="unknown robot 'nao'.*bundled: .*g1.*jaxon"):
        resolve_robot("nao")


def test_g1_spec_loads_with_29_joints_and_the_motor_figures(g1):
    assert g1.num_actuated == 29 and g1.total_mass_kg == pytest.approx(33.34, abs=0.01)
    j = g1.actuated_joints
    assert g1.effort_max[j.index("left_knee_joint")] == 139.0
    assert g1.effort_max[j.index("left_wrist_pitch_joint")] == 5.0
    assert g1.v_max[j.index("waist_yaw_joint")] == 32.0
    g = g1.config.actuator_for("left_ankle_pitch_joint")
    # two 5020 motors: armature 2 x (I1 (g2 g3)^2 + I2 g3^2 + I3), kp = armature (2 pi 10)^2
    g2, g3 = 1 + 46 / 18, 1 + 56 / 16
    arm = 2 * (0.139e-4 * (g2 * g3) ** 2 + 0.017e-4 * g3**2 + 0.169e-4)
    assert g.armature_kgm2 == pytest.approx(arm, rel=1e-5)
    assert g.kp == pytest.approx(arm * (2 * np.pi * 10) ** 2, rel=1e-4)
    assert np.all(g1.stand_q() >= g1.q_lower) and np.all(g1.stand_q() <= g1.q_upper)


def test_g1_fk_pinocchio_matches_mujoco(g1, data_dir):
    """Independent reference: MuJoCo's own MJCF loader on the same file, random poses."""
    m = mujoco.MjModel.from_xml_path(str(data_dir / "robots/unitree_g1/g1.xml"))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(5)
    bodies = [m.body(b).name for b in range(1, m.nbody)]
    sites = [m.site(s).name for s in range(m.nsite)]
    worst = 0.0
    for _ in range(10):
        q = rng.uniform(g1.q_lower, g1.q_upper)
        pos = rng.normal(size=3)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        d.qpos[:3], d.qpos[3:7] = pos, quat
        for i, name in enumerate(g1.actuated_joints):
            d.qpos[m.joint(name).qposadr[0]] = q[i]
        mujoco.mj_kinematics(m, d)
        rot, p = g1.frame_poses(q, bodies + sites, pos, quat)
        nb = len(bodies)
        np.testing.assert_allclose(p[:nb], d.xpos[1:], atol=1e-6)
        np.testing.assert_allclose(rot[:nb], d.xmat[1:].reshape(-1, 3, 3), atol=1e-6)
        np.testing.assert_allclose(p[nb:], d.site_xpos, atol=1e-6)
        worst = max(worst, float(np.abs(p[:nb] - d.xpos[1:]).max()))
    assert worst < 1e-6
    assert matrix_to_quat_wxyz(np.eye(3)).tolist() == [1.0, 0.0, 0.0, 0.0]


def test_robot_info_and_bind_for_g1(data_dir, tmp_path):
    cli = CliRunner()
    res = cli.invoke(app, ["robot", "info", "--robot", "g1"])
    assert res.exit_code == 0, res.output
    assert "29 actuated joints" in res.output
    assert "observation 96-d, style feature 74-d" in res.output
    out = tmp_path / "walk_g1.binding.json"
    res = cli.invoke(app, ["bind", str(data_dir / "mocap/cmu_02_01_walk.bvh"), "--robot", "g1",
                           "-o", str(out), "--no-plot"])
    assert res.exit_code == 0, res.output
    art = json.loads(out.read_text())
    spec = art["robot"]["record"]["spec"]
    assert spec["name"] == "unitree_g1" and len(spec["actuated_joints"]) == 29
    assert 0.6 < art["binding"]["leg_ratio"] < 0.9  # G1's legs are shorter than a human's


def test_an_artifact_for_one_robot_is_refused_for_another(data_dir, tmp_path):
    from hmimic.retarget.config import RetargetConfig
    from hmimic.stages.bind import BindConfig, run_bind
    from hmimic.stages.retarget import run_retarget

    clip = data_dir / "mocap/cmu_02_01_walk.bvh"
    b = run_bind(clip, resolve_robot("g1"), tmp_path / "g1.binding.json", BindConfig(plot=False))
    msg = "made for robot 'unitree_g1' .29 joints., but --robot is 'JAXON_JVRC'"
    with pytest.raises(ConfigError, match=msg):
        run_retarget([clip], resolve_robot("jaxon"), tmp_path / "out",
                     RetargetConfig(filmstrip=False), bindings=[b.output])
    res = CliRunner().invoke(app, ["robot", "info", "--robot", str(tmp_path / "none.yaml")])
    assert res.exit_code == 2 and "robot spec not found" in res.output


def test_spec_yaml_errors_name_the_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nmodel: robots/x.urdf\nbase_link: B\ntermination_height_m: -1\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: field 'termination_height_m'"):
        resolve_robot(bad)
    bad.write_text("name: x\nmodel: robots/x.urdf\nbase_link: B\nfeet: {left: {sole: S}}\n")
    with pytest.raises(ConfigError, match=r"field 'feet.left.link'"):
        resolve_robot(bad)


def test_retarget_limits_narrow_the_ik_range_and_are_checked(data_dir):
    from hmimic.io.robot_files import read_pinocchio_model
    from hmimic.robot.model import load_robot

    jaxon = resolve_robot(None, data_dir)
    model = load_model(jaxon)
    lo, hi = model.retarget_limits()
    i = model.actuated_joints.index("LARM_JOINT4")
    assert model.q_upper[i] > 1.0 and hi[i] == 0.0  # the URDF lets the elbow bend backwards
    assert lo[i] == pytest.approx(model.q_lower[i], abs=1e-5)
    same = np.ones(len(lo), bool)
    same[[i, model.actuated_joints.index("RARM_JOINT4")]] = False
    assert np.array_equal(hi[same], model.q_upper[same])  # every other joint keeps the model's
    full = read_pinocchio_model(jaxon.spec.model_format, jaxon.model_path)
    for bad, msg in [({"LARM_JOINT9": (-1.0, 0.0)}, "LARM_JOINT9"),
                     ({"LARM_JOINT4": (-3.0, 0.0)}, r"retarget_q_limits.LARM_JOINT4.*inside"),
                     ({"LARM_JOINT4": (0.0, -1.0)}, r"retarget_q_limits.LARM_JOINT4")]:
        spec = jaxon.spec.model_copy(update={"retarget_q_limits": bad})
        with pytest.raises((ConfigError, UnknownNameError), match=msg):
            load_robot(spec, full, jaxon.model_path)
