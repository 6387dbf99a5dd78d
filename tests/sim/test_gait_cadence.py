"""A gait clock that follows the command (env.gait.cadence, hmimic.sim.gait): the table by
hand, the env's phase, observation and contact term against a phase integrated here, the deploy
runner's clock (written from policy.json's rule) against the env's, the config's rules, and a
warm start that appends the clock to a clockless policy's observation without changing what
it computes."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hmimic.deploy import runner as D
from hmimic.rl import warm_start as W
from hmimic.rl.export import layout
from hmimic.rl.networks import ActorCritic, Normalizer
from hmimic.sim import gait
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig, GaitConfig, RewardConfig
from hmimic.sim.obs_terms import policy_spec
from hmimic.sim.spaces import GAIT_CLOCK, phase_clock

ROWS = ((0.3, 1.1, 0.58), (2.4, 0.78, 0.23))


def test_the_table_by_hand():
    cycle, stance = gait.cadence_at(ROWS, np.array([0.0, 0.3, 1.35, 2.4, 5.0]))
    np.testing.assert_allclose(cycle, [1.1, 1.1, 0.94, 0.78, 0.78])  # held beyond the rows
    np.testing.assert_allclose(stance, [0.58, 0.58, 0.405, 0.23, 0.23])
    phase = gait.advance(np.array([0.9, 0.9, 0.5]), np.array([2.4, 1.35, 0.05]), 0.02, ROWS,
                         0.1)
    np.testing.assert_allclose(phase, [(0.9 + 0.02 / 0.78) % 1.0, 0.9 + 0.02 / 0.94, 0.5])
    np.testing.assert_allclose(gait.stance_targets(ROWS, np.array([1.35, 0.0]), 0.1),
                               [[0.405], [1.0]])  # standing: both feet down


def test_the_config_rules():
    with pytest.raises(ValueError, match="replaces clock_period_s"):
        GaitConfig(cadence=ROWS, clock_period_s=0.8)
    with pytest.raises(ValueError, match="rising speed"):
        GaitConfig(cadence=(ROWS[1], ROWS[0]))
    with pytest.raises(ValueError, match="stance fraction"):
        GaitConfig(cadence=((0.3, 1.1, 1.0), (2.4, 0.78, 0.23)))
    g = GaitConfig(cadence=ROWS)
    assert g.clocked and g.nominal_period_s == 1.1 and not GaitConfig().clocked
    EnvConfig(rewards=RewardConfig(gait_contact=0.5), gait=g)  # the terms accept its clock


def _env(sim_model, n=2):
    robot, m = sim_model
    cfg = EnvConfig(num_envs=n, reference_init_prob=0.0, nthread=0,
                    gait=GaitConfig(cadence=ROWS), commands={"resample_s": 1000.0},
                    rewards=RewardConfig(gait_contact=0.5, swing_height=-1.0))
    return VecEnv(m, cfg, robot.stand_q(), None, seed=0), robot


def test_the_env_advances_observes_and_scores_its_phase(sim_model):
    env, robot = _env(sim_model)
    obs = env.reset()
    assert obs.shape[1] == policy_spec(env.nu).size + 2 and env.obs_spec.names[-1] == GAIT_CLOCK
    np.testing.assert_allclose(obs[:, -2:], [[0.0, 1.0]] * 2, atol=1e-12)
    env.command[:] = [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]  # walk, stand
    cycle = float(np.interp(1.0, [0.3, 2.4], [1.1, 0.78]))
    stance = float(np.interp(1.0, [0.3, 2.4], [0.58, 0.23]))
    hold, phase, seen = np.tile(robot.stand_q(), (2, 1)), 0.0, set()
    for _ in range(40):
        r = env.step(hold)
        phase = (phase + env.dt / cycle) % 1.0
        np.testing.assert_allclose(env.gait_phase, [phase, 0.0], atol=1e-12)
        np.testing.assert_allclose(r.obs[:, -2:], phase_clock(np.array([phase, 0.0])),
                                   atol=1e-9)
        down = np.stack([env.sensordata[:, env.sens[f"{f}_sole_contact"]][:, 0] > 0
                         for f in ("l", "r")], axis=1)
        want = np.array([[phase < stance, (phase + 0.5) % 1.0 < stance], [True, True]])
        np.testing.assert_array_equal(r.terms["gait_contact"], (down == want).sum(axis=1))
        seen |= set(r.terms["gait_contact"][:1].tolist())
    assert seen == {0.0, 1.0}  # both feet down: the walking clock asks one, or neither
    state = env.get_state()
    env.reset()
    assert (env.gait_phase == 0).all()
    env.set_full_state(state)
    np.testing.assert_allclose(env.gait_phase, [phase, 0.0])  # a resume keeps the phase


def test_the_deploy_runner_advances_the_clock_as_the_env_does(sim_model):
    env, robot = _env(sim_model, n=3)
    env.reset()
    nu = env.nu
    lay = layout([f"j{i}" for i in range(nu)], [1.0] * nu, [0.1] * nu, [10.0] * nu, 50.0,
                 cadence=(ROWS, env.cfg.rewards.min_command))
    assert lay["observation"]["size"] == env.obs_spec.size and "rule" in lay["gait_clock"]
    assert D.clock_period(lay) is None
    clock = D.Cadence(lay, 3, env.dt)
    commands = np.array([[0.5, 0.2, 0.0], [2.0, 0.0, 0.3], [0.05, 0.0, 0.0]])
    env.command[:] = commands
    hold = np.tile(robot.stand_q(), (3, 1))
    for _ in range(25):
        env.step(hold)
        clock.advance(commands)
        np.testing.assert_allclose(clock.phase, env.gait_phase, atol=1e-12)
    import mujoco
    d = mujoco.MjData(sim_model[1])
    obs = D.observe(d, commands[1], np.zeros(nu), lay["observation"]["fields"], None,
                    clock.at(1))
    np.testing.assert_allclose(obs[-2:], phase_clock(env.gait_phase[1:2])[0], atol=1e-12)


def test_a_warm_start_appends_the_clock_without_changing_the_policy():
    torch.manual_seed(0)
    old = ActorCritic(5, 3, (8,), (8,), 0.3, critic_extra_dim=4)
    norm = Normalizer(5)
    norm.update(torch.randn(50, 5) * 2.0 + 1.0)
    state = {"ac": old.state_dict(), "obs_norm": norm.state_dict()}
    wide, added = W.widen_observation(state, 7)
    assert added == 2 and state["ac"]["actor.0.weight"].shape[1] == 5  # the input unchanged
    new, new_norm = ActorCritic(7, 3, (8,), (8,), 0.3, critic_extra_dim=4), Normalizer(7)
    new.load_state_dict(wide["ac"])
    new_norm.load_state_dict(wide["obs_norm"])
    obs, clock, priv = torch.randn(6, 5), torch.randn(6, 2), torch.randn(6, 4)
    x_old, x_new = norm(obs), new_norm(torch.cat([obs, clock], dim=1))
    torch.testing.assert_close(new.actor(x_new), old.actor(x_old))
    torch.testing.assert_close(new.value(torch.cat([x_new, priv], dim=1)),
                               old.value(torch.cat([x_old, priv], dim=1)))
    assert W.widen_observation(wide, 7)[1] == 0
