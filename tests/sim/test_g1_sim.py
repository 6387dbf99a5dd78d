"""The Unitree G1 in the simulator: its own MJCF with hmimic's actuators, sensors, sites, floor
and contacts (hmimic.sim.model_mjcf), the env standing on it, and `robot export`."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.rl.build import make_env
from hmimic.sim.config import PdGain, SimConfig
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.model import SENSORS
from hmimic.stages._robot import resolve_robot
from hmimic.stages._sim import load_sim
from tests.sim.poses import random_pose

#: passive-stance gains for the standing test: the spec's kp x 10 (see test_g1_stands_...)
STIFF = 10.0


@pytest.fixture(scope="module")
def g1(data_dir):
    return resolve_robot("g1", data_dir)


@pytest.fixture(scope="module")
def g1_sim(g1):
    robot, model, xml = load_sim(g1, SimConfig())
    return robot, model, xml


def test_g1_model_has_the_specs_actuators_in_order(g1_sim, data_dir):
    robot, m, _ = g1_sim
    assert m.nu == 29 and m.nq == 7 + 29 and m.nv == 6 + 29
    assert [m.actuator(i).name for i in range(m.nu)] == list(robot.actuated_joints)
    own = mujoco.MjModel.from_xml_path(str(data_dir / "robots/unitree_g1/g1.xml"))
    assert [own.joint(i).name for i in range(1, own.njnt)] == list(robot.actuated_joints)
    assert [m.joint(i).name for i in range(1, m.njnt)] == list(robot.actuated_joints)
    for i, name in enumerate(robot.actuated_joints):
        g = robot.config.actuator_for(name)
        assert m.actuator_gainprm[i, 0] == pytest.approx(g.kp)
        np.testing.assert_allclose(m.actuator_biasprm[i, :3], [0, -g.kp, -g.kd])
        np.testing.assert_allclose(m.actuator_forcerange[i], [-g.effort_nm, g.effort_nm])
        assert m.dof_armature[m.joint(name).dofadr[0]] == pytest.approx(g.armature_kgm2)
    np.testing.assert_allclose(m.jnt_range[1:], np.column_stack([robot.q_lower, robot.q_upper]))
    assert m.body_subtreemass[1] == pytest.approx(own.body_subtreemass[1])
    sim = SimConfig()
    assert m.opt.timestep == sim.timestep_s and m.opt.iterations == sim.solver_iterations
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_g1_sensors_sites_and_contacts(g1_sim):
    robot, m, _ = g1_sim
    assert [m.sensor(i).name for i in range(m.nsensor)] == [n for n, _ in SENSORS]
    assert m.nsensordata == sum(w for _, w in SENSORS)
    for s in ("L_SOLE", "R_SOLE", "L_TOE", "HEAD", "base_imu"):
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s) >= 0
    floor = m.geom("floor")
    colliding = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
    robot_geoms = [g for g in colliding if g != floor.id]
    ct, ca = m.geom_contype[robot_geoms], m.geom_conaffinity[robot_geoms]
    assert not (ct[:, None] & ca[None, :]).any()  # no robot pair can touch
    assert np.all((ct & floor.conaffinity[0]) | (ca & floor.contype[0]))  # each touches the floor
    feet = [m.geom(g).name for g in robot_geoms if "foot" in m.geom(g).name]
    assert len(feet) == 14 and len(robot_geoms) == 33 and m.nkey == 0  # the MJCF's 33
    f = robot.config.feet
    assert f is not None
    for name, link in (("l_sole_contact", f.left.link), ("r_sole_contact", f.right.link)):
        sid = m.sensor(name).id
        assert m.sensor_objtype[sid] == mujoco.mjtObj.mjOBJ_BODY
        assert m.body(int(m.sensor_objid[sid])).name == link


def test_g1_sole_sites_match_pinocchio(g1_sim):
    robot, m, _ = g1_sim
    d, q, quat = random_pose(robot, m, 7, [0.3, -0.2, 0.9])
    sites = ["L_SOLE", "R_SOLE", "L_TOE", "R_TOE", "HEAD"]
    rot, pos = robot.frame_poses(q, sites, d.qpos[:3], quat)
    np.testing.assert_allclose(pos, np.stack([d.site(s).xpos for s in sites]), atol=1e-6)
    np.testing.assert_allclose(rot, np.stack([d.site(s).xmat.reshape(3, 3) for s in sites]),
                               atol=1e-6)


def _stand(g1, sim: SimConfig, steps: int):
    robot, model, _ = load_sim(g1, sim)
    env = make_env(EnvConfig(num_envs=2, sim=sim), robot, model, None, seed=0)
    env.reset()
    target = np.tile(robot.stand_q(), (2, 1))
    heights, fell = [], None
    for i in range(steps):
        res = env.step(target)
        heights.append(env.base_height().copy())
        if fell is None and res.done.any():
            fell = i
    return robot, env, np.array(heights), fell


def test_a_partial_gain_override_keeps_the_spec_gains_elsewhere(g1, g1_sim):
    """`sim.gains` naming the knees only: the knees' actuators take kp 150 / kd 4, every other
    actuator keeps exactly the spec's (the model built without an override)."""
    _, spec_model, _ = g1_sim
    _, model, _ = load_sim(g1, SimConfig(gains=(PdGain(prefix="left_knee", kp=150.0, kd=4.0),
                                                PdGain(prefix="right_knee", kp=150.0, kd=4.0))))
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(model.nu)]
    knee = np.array([n.endswith("_knee_joint") for n in names])
    assert knee.sum() == 2
    np.testing.assert_array_equal(model.actuator_gainprm[knee, 0], 150.0)
    np.testing.assert_array_equal(model.actuator_biasprm[knee, 2], -4.0)
    np.testing.assert_array_equal(model.actuator_gainprm[~knee, 0],
                                  spec_model.actuator_gainprm[~knee, 0])
    np.testing.assert_array_equal(model.actuator_biasprm[~knee, 1:3],
                                  spec_model.actuator_biasprm[~knee, 1:3])


def test_g1_stands_on_its_soles_with_stiff_gains(g1, g1_sim):
    """PD at the stand pose holds 100 policy steps (2 s) with kp x 10 (measured: base 0.752-
    0.759 m, joint error 0.03 rad); with the spec's (mjlab's) kp it tips forwards within 1.5 s
    (next test): the ankles' 2 x 28.5 N m/rad and the waist's 28.5 are below the gravity
    stiffness m g h of the body over the ankles (about 200 N m/rad) and of the torso over the
    waist (about 24), so only an active policy balances at those gains."""
    spec = g1.spec
    sim = SimConfig(gains=tuple(PdGain(prefix=j, kp=STIFF * spec.actuator_for(j).kp,
                                       kd=spec.actuator_for(j).kd)
                                for j in g1_sim[0].actuated_joints))
    robot, env, h, fell = _stand(g1, sim, 100)
    assert fell is None
    assert h.min() > 0.7 > robot.config.termination_height_m
    assert np.abs(env.qpos[:, 7:] - robot.stand_q()).max() < 0.06
    s = env.sensordata
    for foot in ("l_sole_contact", "r_sole_contact"):
        assert np.all(s[:, env.sens[foot]][:, 0] > 0)  # found contacts on each sole
    others = s[:, env.sens["floor_contacts_all"]][:, 0] - s[:, env.sens["l_sole_contact"]][:, 0] \
        - s[:, env.sens["r_sole_contact"]][:, 0]
    assert np.all(others == 0)
    load = np.linalg.norm(s[:, env.sens["l_sole_contact"]][:, 1:], axis=1) \
        + np.linalg.norm(s[:, env.sens["r_sole_contact"]][:, 1:], axis=1)
    weight = env.model.body_subtreemass[1] * 9.81
    np.testing.assert_allclose(load, weight, rtol=0.1)


def test_g1_with_the_spec_gains_holds_then_tips_forwards(g1):
    """Measured: the stand holds above 0.7 m for the first 0.5 s, then sinks and tips forwards
    (a fall at step 71 of 100). If this fails because it stands, update the test above."""
    _, _, h, fell = _stand(g1, SimConfig(), 100)
    assert h[:25].min() > 0.7
    assert fell is not None and 40 < fell < 100


def test_g1_robot_export_loads_from_any_folder(tmp_path, monkeypatch):
    out = tmp_path / "g1.xml"
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["robot", "export", "--robot", "g1", "-o", str(out)])
    assert res.exit_code == 0, res.output
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 29 and m.nmesh > 0 and m.nsensor == len(SENSORS)
