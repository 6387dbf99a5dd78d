"""Robot loading: JAXON's actuated joints, limits, mass, quirks; numeric FK against pinocchio."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from hmimic.errors import InputFileError, UnknownNameError
from hmimic.io.robot_files import read_hull, read_pinocchio_model, read_vrml_model
from hmimic.robot.kinematics import fk_frames, tree_from_robot
from hmimic.robot.model import load_robot
from hmimic.skeleton.rotations import matrix_to_quat_wxyz
from hmimic.stages._robot import bundled_spec, load_model, resolve_robot


def test_jaxon_has_31_actuated_joints_and_urdf_mass(robot):
    assert robot.num_actuated == 31
    assert robot.model.nq == 7 + 31 and robot.model.nv == 6 + 31
    assert robot.total_mass_kg == pytest.approx(131.742, abs=1e-3)
    locked = {"HEAD_JOINT0", "HEAD_JOINT1", "motor_joint", "LARM_F_JOINT0", "RARM_F_JOINT1"}
    assert not locked & set(robot.actuated_joints)
    # the full model keeps the continuous lidar joint with its two q values (cos, sin)
    jid = robot.full.getJointId("motor_joint")
    assert robot.full.nqs[jid] == 2


def test_limits_come_from_the_urdf(robot, urdf):
    root = ET.parse(urdf).getroot()
    limits = {j.get("name"): j.find("limit").attrib for j in root.findall("joint")}
    for i, name in enumerate(robot.actuated_joints):
        lim = limits[name]
        assert robot.q_lower[i] == pytest.approx(float(lim["lower"]))
        assert robot.q_upper[i] == pytest.approx(float(lim["upper"]))
        assert robot.v_max[i] == pytest.approx(float(lim["velocity"]))
        assert robot.effort_max[i] == pytest.approx(float(lim["effort"]))


def test_nominal_pose_is_inside_limits_with_arms_abducted(robot):
    assert np.all(robot.nominal_q >= robot.q_lower) and np.all(robot.nominal_q <= robot.q_upper)
    j = robot.actuated_joints
    assert robot.nominal_q[j.index("LARM_JOINT2")] == pytest.approx(0.2762)
    assert robot.nominal_q[j.index("RARM_JOINT2")] == pytest.approx(-0.2762)


def test_numeric_fk_matches_pinocchio(robot):
    tree = tree_from_robot(robot)
    rng = np.random.default_rng(7)
    q = rng.uniform(robot.q_lower, robot.q_upper, size=(8, 31))
    base_rot = pin.rpy.rpyToMatrix(0.3, -0.2, 1.1)
    base_pos = np.array([0.4, -0.3, 1.0])
    rot, pos = fk_frames(tree, q, base_rot, base_pos)
    for b in range(len(q)):
        r_ref, p_ref = robot.frame_poses(q[b], list(tree.frame_names), base_pos,
                                         matrix_to_quat_wxyz(base_rot))
        np.testing.assert_allclose(pos[b], p_ref, atol=1e-12)
        np.testing.assert_allclose(rot[b], r_ref, atol=1e-12)


def test_sole_frames_sit_on_the_lowest_hull_vertex(robot, data_dir):
    hull = read_hull(data_dir / "robots/JAXON_JVRC/convex_hull/LLEG_LINK5.wrl")
    cfg = robot.config.extra_frames["L_SOLE"]
    assert cfg.xyz[2] == pytest.approx(hull[:, 2].min(), abs=1e-6)
    _, pos = robot.frame_poses(robot.nominal_q, ["L_SOLE", "R_SOLE", "BODY"])
    assert pos[0, 2] == pytest.approx(pos[1, 2]) and pos[0, 2] < pos[2, 2] - 1.0


def test_vrml_rotor_data_and_masses(data_dir):
    m = read_vrml_model(data_dir / "robots/JAXON_JVRC/JAXON_JVRCmain.wrl")
    knee = m.joints["LLEG_JOINT3"]
    assert knee.gear_ratio == 240 and knee.rotor_inertia_kgm2 == pytest.approx(7e-6)
    assert knee.armature_kgm2 == pytest.approx(240**2 * 7e-6)
    arms = [m.joints[f"LLEG_JOINT{i}"].armature_kgm2 for i in range(6)]
    assert 0.4 <= min(arms) and max(arms) <= 1.5
    assert m.segments["BODY"].mass_kg == pytest.approx(17.38)
    assert m.total_mass_kg == pytest.approx(112.913, abs=1e-3)


def test_bad_robot_inputs(tmp_path, urdf):
    cfg = bundled_spec("jaxon")
    with pytest.raises(InputFileError, match="file not found"):
        load_model(resolve_robot(tmp_path / "none.urdf"))
    broken = tmp_path / "broken.urdf"
    broken.write_text(urdf.read_text()[:5000])
    with pytest.raises(InputFileError, match="not valid XML"):
        load_model(resolve_robot(broken))
    full = read_pinocchio_model("urdf", urdf)
    bad_cfg = cfg.model_copy(update={"roles": {**cfg.roles, "l_knee": "NO_SUCH_FRAME"}})
    with pytest.raises(UnknownNameError, match="NO_SUCH_FRAME.*valid names: .*LLEG_JOINT3"):
        load_robot(bad_cfg, full, urdf)
    bad_lock = cfg.model_copy(update={"locked_joints": {"NECK": 0.0}})
    with pytest.raises(UnknownNameError, match="NECK"):
        load_robot(bad_lock, full, urdf)


def test_pinocchio_and_mujoco_agree_on_the_same_urdf(robot, urdf):
    """Independent reference: MuJoCo's URDF import (root welded at BODY) vs pinocchio."""
    import mujoco

    from hmimic.io.robot_files import urdf_without_geometry

    xml = urdf_without_geometry(urdf).replace(
        '<robot name="JAXON_JVRC">',
        '<robot name="JAXON_JVRC"><mujoco><compiler fusestatic="false"/></mujoco>', 1)
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    q = np.random.default_rng(11).uniform(robot.q_lower, robot.q_upper)
    for i, name in enumerate(robot.actuated_joints):
        d.qpos[m.joint(name).qposadr[0]] = q[i]
    mujoco.mj_kinematics(m, d)
    names = [m.body(b).name for b in range(1, m.nbody)]
    rot, pos = robot.frame_poses(q, names)
    np.testing.assert_allclose(pos, d.xpos[1:], atol=1e-6)
    np.testing.assert_allclose(rot, d.xmat[1:].reshape(-1, 3, 3), atol=1e-6)
