"""The env's capture-point term on the real models: its CoM sensors against MuJoCo's subtree CoM
and a finite difference, the sole rectangles against the collision geoms' footprints, and the
term itself after a kick beyond the no-step bound against the linear inverted pendulum."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.model import geom_footprint_xy, sole_geoms, stand_qpos
from hmimic.sim.support import GRAVITY_M_S2, footprint_world

STAND = {"lin_vel_x": (0.0, 0.0), "yaw_rate": (0.0, 0.0), "stand_prob": 1.0}


def _sensor(m, d, name):
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)
    return d.sensordata[m.sensor_adr[i]:m.sensor_adr[i] + m.sensor_dim[i]].copy()


def test_com_sensors_are_the_whole_body_com_and_its_velocity(sim_model):
    """com_pos_world is the base subtree's CoM; com_lin_vel_world its time derivative, checked
    by moving the state along a random velocity for 1e-6 s."""
    robot, m = sim_model
    rng = np.random.default_rng(0)
    d = mujoco.MjData(m)
    d.qpos[:] = stand_qpos(m, robot.stand_q())
    d.qpos[7:] += rng.uniform(-0.2, 0.2, m.nq - 7)
    d.qvel[:] = rng.normal(size=m.nv)
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(_sensor(m, d, "com_pos_world"), d.subtree_com[1], atol=1e-12)
    eps, q1 = 1e-6, d.qpos.copy()
    mujoco.mj_integratePos(m, q1, d.qvel, eps)
    d1 = mujoco.MjData(m)
    d1.qpos[:] = q1
    mujoco.mj_kinematics(m, d1)
    mujoco.mj_comPos(m, d1)
    fd = (d1.subtree_com[1] - d.subtree_com[1]) / eps
    np.testing.assert_allclose(_sensor(m, d, "com_lin_vel_world"), fd, atol=1e-4)


def test_sole_rectangles_bound_each_soles_collision_footprint(sim_model):
    robot, m = sim_model
    env = VecEnv(m, EnvConfig(num_envs=1, nthread=0, commands=STAND), robot.stand_q())
    env.reset()
    d = mujoco.MjData(m)
    d.qpos[:] = env.state[0, 1:1 + m.nq]
    mujoco.mj_forward(m, d)
    s = env.sensordata
    axes = np.stack([s[:, env.sens[f"{f}_sole_xaxis_world"]] for f in ("l", "r")], axis=1)
    corners = footprint_world(env.sole_pos_world()[:, :, :2], axes, env.sole_rect)[0]
    for f, geoms in enumerate(sole_geoms(m)):
        pts = np.array([p for g in geoms for p in geom_footprint_xy(m, d, g)])
        mine = corners[4 * f:4 * f + 4]
        np.testing.assert_allclose(mine.min(axis=0), pts.min(axis=0), atol=2e-3)
        np.testing.assert_allclose(mine.max(axis=0), pts.max(axis=0), atol=2e-3)


def _kicked_env(m, robot, weight, commands):
    cfg = EnvConfig(num_envs=2, nthread=0, commands=commands,
                    rewards={"capture": weight, "capture_max_m": 0.25})
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    stand = np.tile(robot.stand_q(), (2, 1))
    env.step(stand)
    env.kick(np.array([0]), np.array([[0.8, 0.0]]))
    return env, env.step(stand)


def test_a_kick_beyond_the_bound_costs_its_lip_excursion(sim_model):
    """Robot 0 is kicked forward at 0.8 m/s (beyond its no-step bound), robot 1 is not: the
    term is 0 for robot 1 and, for robot 0, the pendulum's capture point c + v / w0 past the
    front edge of the soles, from the simulated CoM and the soles' collision footprints."""
    robot, m = sim_model
    env, res = _kicked_env(m, robot, -1.0, STAND)
    s = env.sensordata
    com, vel = s[0, env.sens["com_pos_world"]], s[0, env.sens["com_lin_vel_world"]]
    soles = env.sole_pos_world()[0]
    d = mujoco.MjData(m)
    d.qpos[:] = env.state[0, 1:1 + m.nq]
    mujoco.mj_forward(m, d)
    front = max(p[0] for g in sum(sole_geoms(m), []) for p in geom_footprint_xy(m, d, g))
    xi_x = com[0] + vel[0] / np.sqrt(GRAVITY_M_S2 / (com[2] - soles[:, 2].min()))
    assert vel[0] > 0.6
    assert res.terms["capture"][1] == 0.0
    assert 0.02 < xi_x - front < 0.25
    assert res.terms["capture"][0] == pytest.approx(xi_x - front, abs=0.01)
    assert res.reward[0] < res.reward[1]


def test_the_term_is_off_at_weight_zero_and_under_moving_commands(sim_model):
    robot, m = sim_model
    _, off = _kicked_env(m, robot, 0.0, STAND)
    _, moving = _kicked_env(m, robot, -1.0, {"lin_vel_x": (0.5, 0.5), "stand_prob": 0.0})
    np.testing.assert_array_equal(off.terms["capture"], 0.0)
    np.testing.assert_array_equal(moving.terms["capture"], 0.0)
