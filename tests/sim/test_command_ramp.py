"""Ramped forward-speed commands (env.commands.ramp_prob): the env's command rises to the drawn
speed at the drawn rate, starting from 0 after a reset in the stand pose."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from hmimic.sim.commands import CommandRamp
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import CommandConfig, EnvConfig

DT = 0.02


def test_ramp_rises_at_its_rate_then_holds_the_target():
    cfg = CommandConfig(ramp_prob=1.0, ramp_accel_m_s2=(0.5, 0.5))
    ramp = CommandRamp(cfg, 2, DT)
    command = np.array([[1.0, 0.0, 0.1], [0.2, 0.0, 0.0]])
    ramp.start(np.random.default_rng(0), command, np.arange(2), np.array([0.0, 0.8]))
    np.testing.assert_allclose(command[:, 0], [0.0, 0.8])  # restarted from the given speeds
    seen = []
    for _ in range(150):
        ramp.advance(command)
        seen.append(command[:, 0].copy())
    seen_a = np.array(seen)
    k = np.arange(1, 151)
    np.testing.assert_allclose(seen_a[:, 0], np.minimum(0.5 * DT * k, 1.0), atol=1e-12)
    np.testing.assert_allclose(seen_a[:, 1], np.maximum(0.8 - 0.5 * DT * k, 0.2), atol=1e-12)
    assert command[0, 2] == 0.1  # yaw and lateral commands are not ramped


def test_no_ramp_draws_nothing_and_changes_nothing():
    ramp = CommandRamp(CommandConfig(), 3, DT)
    rng = np.random.default_rng(4)
    before = rng.bit_generator.state
    command = np.array([[0.9, 0.0, 0.0]] * 3)
    ramp.start(rng, command, np.arange(3), np.zeros(3))
    ramp.advance(command)
    assert rng.bit_generator.state == before
    np.testing.assert_array_equal(command[:, 0], 0.9)


def test_share_of_ramps_follows_ramp_prob():
    ramp = CommandRamp(CommandConfig(ramp_prob=0.3, ramp_accel_m_s2=(0.1, 1.0)), 20000, DT)
    command = np.ones((20000, 3))
    ramp.start(np.random.default_rng(1), command, np.arange(20000), np.zeros(20000))
    ramping = ramp.rate_m_s2 > 0
    assert abs(ramping.mean() - 0.3) < 0.015
    assert np.all(command[ramping, 0] == 0.0) and np.all(command[~ramping, 0] == 1.0)
    assert ramp.rate_m_s2[ramping].min() >= 0.1 and ramp.rate_m_s2[ramping].max() <= 1.0


@pytest.mark.parametrize("bad", [(0.0, 1.0), (1.0, 0.5), (-0.2, 0.3)])
def test_bad_ramp_rates_are_refused(bad):
    with pytest.raises(ValidationError, match="ramp_accel_m_s2"):
        CommandConfig(ramp_accel_m_s2=bad)


def _env(sim_model, ramp_prob: float, seed: int = 3) -> VecEnv:
    robot, m = sim_model
    cmd = CommandConfig(lin_vel_x=(0.5, 1.0), yaw_rate=(0.0, 0.0), ramp_prob=ramp_prob,
                        ramp_accel_m_s2=(0.4, 0.8), resample_s=0.4)
    cfg = EnvConfig(num_envs=4, nthread=0, commands=cmd, reference_init_prob=0.0)
    return VecEnv(m, cfg, robot.stand_q(), None, seed=seed)


def test_env_ramps_from_rest_and_from_the_old_command_at_a_resample(sim_model):
    robot, _ = sim_model
    env = _env(sim_model, 1.0)
    env.reset()
    np.testing.assert_array_equal(env.command[:, 0], 0.0)  # at rest: every ramp starts at 0
    target, rate = env.ramp.target_m_s.copy(), env.ramp.rate_m_s2.copy()
    assert np.all((target >= 0.5) & (target <= 1.0)) and np.all((rate >= 0.4) & (rate <= 0.8))
    stand = np.tile(robot.stand_q(), (4, 1))
    for k in range(1, 20):  # the resample is due at step 20 (0.4 s)
        env.step(stand)
        np.testing.assert_allclose(env.command[:, 0], np.minimum(rate * DT * k, target))
    before = env.command[:, 0].copy()
    env.step(stand)  # step 20: the ramp advances once more, then the resample restarts it
    moved = np.minimum(before + rate * DT, target)
    np.testing.assert_allclose(env.command[:, 0], moved)
    assert not np.allclose(env.ramp.target_m_s, target)  # new targets, from where it was


def test_env_without_ramps_jumps_to_the_command(sim_model):
    env = _env(sim_model, 0.0)
    env.reset()
    assert np.all(env.command[:, 0] >= 0.5)
    assert not env.ramp.rate_m_s2.any()


def test_ramp_state_is_restored_exactly(sim_model):
    robot, _ = sim_model
    a, b = _env(sim_model, 1.0), _env(sim_model, 1.0, seed=9)
    a.reset()
    stand = np.tile(robot.stand_q(), (4, 1))
    for _ in range(5):
        a.step(stand)
    b.set_full_state(a.get_state())
    for _ in range(30):  # across the resample at step 20
        a.step(stand)
        b.step(stand)
        np.testing.assert_array_equal(a.command, b.command)
