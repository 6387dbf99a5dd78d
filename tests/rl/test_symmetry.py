"""The actor's left-right symmetry loss (hmimic.rl.symmetry): the observation map against the
simulator's own observation of a mirrored state, the action map against joint targets, and the
loss in training."""

from __future__ import annotations

import numpy as np
import torch

from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.mirror import action_mirror, mirror_map, observation_mirror


def _random_state(robot, model, rng):
    n = model.nu
    qpos = np.concatenate([[0.3, 0.1, 0.95], [1.0, 0.0, 0.0, 0.0], robot.stand_q()])
    axis_angle = rng.normal(0.0, 0.15, 3)
    ang = np.linalg.norm(axis_angle)
    qpos[3:7] = np.concatenate([[np.cos(ang / 2)], np.sin(ang / 2) * axis_angle / ang])
    lo, hi = model.jnt_range[1:, 0], model.jnt_range[1:, 1]
    qpos[7:] = np.clip(qpos[7:] + rng.normal(0.0, 0.2, n), lo, hi)
    qvel = rng.normal(0.0, 0.5, model.nv)
    return qpos, qvel


def _mirrored_state(qpos, qvel, perm, sign):
    m = np.array([1.0, -1.0, 1.0])
    qp, qv = qpos.copy(), qvel.copy()
    qp[:3] *= m
    qp[3:7] *= [1.0, -1.0, 1.0, -1.0]
    qp[7:] = sign * qpos[7:][perm]
    qv[:3] *= m  # world-frame linear velocity
    qv[3:6] = -m * qvel[3:6]  # body-frame angular velocity, a pseudo-vector
    qv[6:] = sign * qvel[6:][perm]
    return qp, qv


def test_observation_mirror_is_the_observation_of_the_mirrored_state(sim_model):
    """An arbitrary state (tilted base, joints off the stand pose, random velocities, command
    and last action) and its reflection, both put into the simulator: the env's observation of
    the second is the map applied to its observation of the first."""
    robot, model = sim_model
    rng = np.random.default_rng(3)
    perm, sign = mirror_map(model)
    env = VecEnv(model, EnvConfig(num_envs=2, nthread=0), robot.stand_q(), None, seed=0)
    env.reset()
    qpos, qvel = _random_state(robot, model, rng)
    qp_m, qv_m = _mirrored_state(qpos, qvel, perm, sign)
    env.set_state(np.arange(2), np.stack([qpos, qp_m]), np.stack([qvel, qv_m]))
    cmd = np.array([0.7, 0.2, -0.3])
    env.command[:] = [cmd, cmd * [1.0, -1.0, -1.0]]
    act = robot.stand_q() + rng.normal(0.0, 0.1, model.nu)
    env.action[:] = [act, sign * act[perm]]
    obs = env.observe()
    index, osign = observation_mirror(env.obs_spec, perm, sign)
    assert np.abs(obs[0] - obs[1]).max() > 0.1  # the two states really differ
    np.testing.assert_allclose(osign * obs[0][index], obs[1], atol=1e-9)
    np.testing.assert_allclose(osign * (osign * obs[0][index])[index], obs[0])  # an involution


def test_action_mirror_mirrors_the_joint_targets(sim_model):
    """target = offset + scale a: the mirrored action's targets are the mirrored targets, for
    an offset that is not symmetric and a per-joint scale."""
    _, model = sim_model
    rng = np.random.default_rng(0)
    perm, sign = mirror_map(model)
    offset, scale = rng.normal(0.0, 0.3, model.nu), rng.uniform(0.1, 0.5, model.nu)
    index, gain, bias = action_mirror(perm, sign, offset, scale)
    a = rng.normal(0.0, 1.0, model.nu)
    a_m = gain * a[index] + bias
    np.testing.assert_allclose(offset + scale * a_m, sign * (offset + scale * a)[perm])
    np.testing.assert_allclose(gain * a_m[index] + bias, a)  # mirrored twice: a again


def test_symmetry_loss_falls_under_its_own_gradient(sim_model):
    """The normalised mirror equals the normaliser applied to the mirrored raw observation; a
    few Adam steps on L_sym alone shrink it 10x from a random actor's."""
    from hmimic.rl.networks import ActorCritic, Normalizer
    from hmimic.rl.symmetry import MirrorMaps, mirrored_normalized, symmetry_loss
    from hmimic.sim.obs_terms import policy_spec

    robot, model = sim_model
    perm, sign = mirror_map(model)
    spec = policy_spec(model.nu)
    maps = MirrorMaps.build(*observation_mirror(spec, perm, sign), perm, sign, robot.stand_q(),
                            np.full(model.nu, 0.25))
    torch.manual_seed(0)
    raw = torch.randn(256, spec.size) * 0.5 + 0.2
    norm = Normalizer(spec.size)
    norm.update(raw * 1.5)
    o = norm(raw)
    torch.testing.assert_close(mirrored_normalized(o, norm, maps), norm(maps.obs(raw)))
    ac = ActorCritic(spec.size, model.nu, (64,), (8,), 0.2, 0, "default")
    opt = torch.optim.Adam(ac.actor.parameters(), lr=3e-3)
    first = float(symmetry_loss(ac, o, norm, maps).detach())
    assert first > 1e-3
    for _ in range(300):
        loss = symmetry_loss(ac, o, norm, maps)
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert float(symmetry_loss(ac, o, norm, maps).detach()) < first / 10


def test_training_with_the_symmetry_loss_logs_it_and_resumes(sim_model, retargeted, tmp_path):
    """symmetry_loss > 0: the PPO update logs ppo/symmetry; a checkpoint round trip keeps the
    action map (from the checkpoint's mapping)."""
    from hmimic.stages._checkpoint import load_checkpoint, save_checkpoint
    from hmimic.stages._sim import build_runner
    from tests.rl.params import flat_config

    cfg = flat_config(symmetry_loss=0.5, steps_per_env=4, actor_hidden=(8,), critic_hidden=(8,),
                      motion_critic_hidden=(8,), critic_batch=8, compile=False,
                      env=EnvConfig(num_envs=2, nthread=0))
    run = build_runner(cfg, None, retargeted)
    m = run.train_iteration()
    assert np.isfinite(m["ppo/symmetry"]) and m["ppo/symmetry"] > 0
    save_checkpoint(run, tmp_path / "checkpoint.pt", None)
    again = build_runner(cfg, None, retargeted)
    load_checkpoint(again, tmp_path / "checkpoint.pt")
    assert again.alg.mirror is not None
    torch.testing.assert_close(again.alg.mirror.act_bias, run.alg.mirror.act_bias)
    no_sym = cfg.ppo.model_copy(update={"symmetry_loss": 0.0})
    off = build_runner(cfg.model_copy(update={"ppo": no_sym}), None, retargeted)
    assert off.alg.mirror is None and "ppo/symmetry" not in off.train_iteration()
