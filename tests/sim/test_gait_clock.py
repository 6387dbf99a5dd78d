"""The gait clock (env.gait, rewards.gait_contact / swing_height): hand-computed phases and
terms, the env's observation and terms against them, its mirror rule, the deploy runner's
clock against the env's, and the config rule that the terms need a clock."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hmimic.deploy import runner as D
from hmimic.rl.export import layout
from hmimic.sim import rewards as R
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig, GaitConfig, RewardConfig
from hmimic.sim.mirror import observation_mirror
from hmimic.sim.obs_terms import policy_spec
from hmimic.sim.spaces import GAIT_CLOCK, gait_clock, gait_phase

PERIOD = 0.8


def test_phases_and_clock_by_hand():
    t = np.array([0.0, 0.2, 0.5, 0.8, 1.0])
    np.testing.assert_allclose(gait_phase(t, PERIOD), [[0.0, 0.5], [0.25, 0.75],
                                                        [0.625, 0.125], [0.0, 0.5],
                                                        [0.25, 0.75]], atol=1e-12)
    np.testing.assert_allclose(gait_clock(t, PERIOD)[:2], [[0.0, 1.0], [1.0, 0.0]], atol=1e-12)
    # half a period on (the other foot's phase) negates both components: the mirror rule
    np.testing.assert_allclose(gait_clock(t + PERIOD / 2, PERIOD), -gait_clock(t, PERIOD),
                               atol=1e-12)


def test_contact_and_swing_terms_by_hand():
    phase = np.array([[0.1, 0.6], [0.1, 0.6], [0.7, 0.2]])
    contact = np.array([[True, False], [True, True], [True, False]])
    # row 0: both agree; row 1: the right foot touches in its swing; row 2: neither agrees
    np.testing.assert_array_equal(R.gait_contact(phase, contact, 0.55), [2.0, 1.0, 0.0])
    height = np.array([[0.08, 0.0], [0.0, 0.1], [0.3, 0.0]])
    off = np.array([[True, False], [True, True], [False, False]])
    np.testing.assert_allclose(R.swing_height(height, ~off, 0.08),
                               [0.0, 0.08**2 + 0.02**2, 0.0], atol=1e-15)


def test_the_env_observes_its_clock_and_scores_its_feet(sim_model):
    robot, m = sim_model
    cfg = EnvConfig(num_envs=2, reference_init_prob=0.0, nthread=0,
                    gait=GaitConfig(clock_period_s=PERIOD),
                    rewards=RewardConfig(gait_contact=0.2, swing_height=-10.0))
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=0)
    obs = env.reset()
    base = policy_spec(env.nu).size
    assert obs.shape == (2, base + 2) and env.obs_spec.names[-1] == GAIT_CLOCK
    np.testing.assert_allclose(obs[:, -2:], [[0.0, 1.0]] * 2, atol=1e-12)
    np.testing.assert_allclose(obs[:, :base], VecEnv(m, cfg.model_copy(update={
        "gait": GaitConfig(), "rewards": RewardConfig()}), robot.stand_q(), None,
        seed=0).reset())  # the paper's layout is a prefix
    hold, seen = np.tile(robot.stand_q(), (2, 1)), set()
    for k in range(1, 31):
        r = env.step(hold)
        t = k * env.dt
        np.testing.assert_allclose(r.obs[:, -2:], gait_clock(np.full(2, t), PERIOD),
                                   atol=1e-9)
        stance = gait_phase(np.full(2, t), PERIOD) < 0.55
        down = np.stack([env.sensordata[:, env.sens[f"{f}_sole_contact"]][:, 0] > 0
                         for f in ("l", "r")], axis=1)
        np.testing.assert_array_equal(r.terms["gait_contact"], (down == stance).sum(axis=1))
        height = env.sole_pos_world()[:, :, 2]  # flat floor at z = 0
        np.testing.assert_allclose(r.terms["swing_height"],
                                   (((height - 0.08) ** 2) * ~down).sum(axis=1), atol=1e-12)
        if k == 1:  # still falling the 2 mm: both feet count as swinging, 8 cm short
            assert not down.any() and (r.terms["swing_height"] > 2 * 0.07**2).all()
        if k >= 5:  # landed (the stand pose holds the soles 2 mm up): both soles down, so
            assert down.all()  # the feet in their stance agree and no foot swings
            np.testing.assert_array_equal(r.terms["gait_contact"], stance.sum(axis=1))
            np.testing.assert_array_equal(r.terms["swing_height"], 0.0)
            seen |= set(r.terms["gait_contact"].tolist())
    assert seen == {1.0, 2.0} and not r.done.any()  # one foot in its swing from 0.04 s


def test_mirror_negates_the_clock():
    spec = policy_spec(3, PERIOD)
    index, sign = observation_mirror(spec, np.array([2, 1, 0]), np.ones(3))
    sl = spec.slices()[GAIT_CLOCK]
    np.testing.assert_array_equal(index[sl], [sl.start, sl.start + 1])
    np.testing.assert_array_equal(sign[sl], [-1.0, -1.0])


def test_deploy_runner_reads_the_clock_as_the_env_does(sim_model):
    _, m = sim_model
    nu = m.nu
    lay = layout([f"j{i}" for i in range(nu)], [1.0] * nu, [0.1] * nu, [10.0] * nu, 50.0,
                 gait_period_s=PERIOD)
    assert lay["observation"]["size"] == policy_spec(nu).size + 2
    assert D.clock_period(lay) == PERIOD and D.clock_period({}) is None
    d = mujoco.MjData(m)
    d.time = 0.34
    obs = D.observe(d, np.zeros(3), np.zeros(nu), lay["observation"]["fields"], PERIOD)
    np.testing.assert_allclose(obs[-2:], gait_clock(np.array([0.34]), PERIOD)[0], atol=1e-12)
    with pytest.raises(KeyError, match=GAIT_CLOCK):  # a clock field without a period
        D.observe(d, np.zeros(3), np.zeros(nu), lay["observation"]["fields"])


def test_gait_terms_need_a_clock():
    with pytest.raises(ValueError, match="gait.clock_period_s"):
        EnvConfig(rewards=RewardConfig(gait_contact=0.1))
    with pytest.raises(ValueError, match="gait.clock_period_s"):
        EnvConfig(rewards=RewardConfig(swing_height=-1.0))
    EnvConfig(rewards=RewardConfig(gait_contact=0.1), gait=GaitConfig(clock_period_s=0.8))
