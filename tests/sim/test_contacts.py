"""Contact-point slip against rigid motions whose point velocities are known by hand."""

import mujoco
import numpy as np

from hmimic.sim.backend import STATE_SPEC
from hmimic.sim.contacts import contact_point_speed, feet_contact_slip
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.model import sole_geoms


def _standing(sim_model):
    robot, m = sim_model
    env = VecEnv(m, EnvConfig(num_envs=1, nthread=0), robot.stand_q(), None, seed=0)
    env.reset()
    for _ in range(25):  # settle on both soles
        env.step(robot.stand_q()[None])
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, env.state[0], STATE_SPEC)
    return m, d, env


def _rigid(m, d, v_xy=(0.0, 0.0), yaw_rate=0.0):
    """The settled state moved as one rigid body: base twist only, joints still."""
    d.qvel[:] = 0.0
    d.qvel[0:2] = v_xy
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, d.qpos[3:7])
    # the free joint's angular velocity is in the base frame: a pure world-z turn
    d.qvel[3:6] = rot.reshape(3, 3).T @ [0.0, 0.0, yaw_rate]
    mujoco.mj_forward(m, d)


def test_a_rigid_translation_moves_every_contact_point_at_its_speed(sim_model):
    m, d, _ = _standing(sim_model)
    feet = sole_geoms(m)
    _rigid(m, d, v_xy=(0.3, 0.4))
    for geoms in feet:
        body = int(m.geom_bodyid[geoms[0]])
        assert abs(contact_point_speed(m, d, geoms, body) - 0.5) < 1e-9


def test_a_rigid_yaw_moves_each_contact_point_at_omega_times_its_radius(sim_model):
    m, d, _ = _standing(sim_model)
    _rigid(m, d, yaw_rate=0.8)
    base = d.xpos[m.jnt_bodyid[0]].copy()
    f = np.zeros(6)
    for geoms in sole_geoms(m):
        num = den = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            if c.geom1 in geoms or c.geom2 in geoms:
                mujoco.mj_contactForce(m, d, i, f)
                num += abs(f[0]) * 0.8 * np.hypot(*(c.pos[:2] - base[:2]))
                den += abs(f[0])
        assert den > 0
        body = int(m.geom_bodyid[geoms[0]])
        np.testing.assert_allclose(contact_point_speed(m, d, geoms, body), num / den, rtol=1e-6)


def test_a_standing_robot_has_still_contacts_and_a_lifted_foot_none(sim_model):
    m, d, env = _standing(sim_model)
    feet = sole_geoms(m)
    slip = feet_contact_slip(env.models, env.state, feet, mujoco.MjData(m))
    assert slip.shape == (1, 2) and (slip < 0.01).all()
    d.qpos[2] += 0.2  # lifted clear of the floor
    mujoco.mj_forward(m, d)
    assert np.isnan(contact_point_speed(m, d, feet[0], int(m.geom_bodyid[feet[0][0]])))
