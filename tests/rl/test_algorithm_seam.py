"""The algorithm object works with any vectorised env that gives observations, rewards and
dones: here a toy task with no MuJoCo and no motion critic, written against AmpPpo alone."""

from __future__ import annotations

import numpy as np

from hmimic.rl.algorithm import AmpPpo
from tests.rl.params import flat_config


class PointToOrigin:
    """N points on a line; the action moves them; reward -|x|; episodes of 20 steps."""

    def __init__(self, n: int, seed: int):
        self.rng, self.n = np.random.default_rng(seed), n
        self.x, self.t = self.rng.uniform(-2, 2, n), np.zeros(n, dtype=int)

    def obs(self) -> np.ndarray:
        return self.x[:, None].copy()

    def step(self, a: np.ndarray):
        self.x = np.clip(self.x + 0.2 * np.clip(a[:, 0], -1, 1), -3, 3)
        self.t += 1
        r = -np.abs(self.x)
        done = self.t >= 20
        self.x[done] = self.rng.uniform(-2, 2, done.sum())
        self.t[done] = 0
        return self.obs(), r, done, done.copy()


def _train(iterations: int, seed: int = 0) -> float:
    cfg = flat_config(seed=seed, steps_per_env=20, actor_hidden=(32,), critic_hidden=(32,),
                      epochs=4, minibatches=2, learning_rate=3e-3, init_std=0.5)
    env = PointToOrigin(16, seed)
    alg = AmpPpo(cfg, obs_dim=1, act_dim=1, num_envs=env.n)
    obs, returns = env.obs(), []
    for _ in range(iterations):
        total = 0.0
        for _ in range(cfg.runner.steps_per_env):
            obs2, r, done, timeout = env.step(alg.act(obs))
            alg.process_step(r, done, timeout & False)
            obs, total = obs2, total + float(r.mean())
        alg.finish_rollout(obs)
        m = alg.update()
        assert "ppo/value_loss" in m and not any(k.startswith("critic/") for k in m)
        returns.append(total)
    return float(np.mean(returns[-5:])) - float(np.mean(returns[:5]))


def test_ppo_learns_a_toy_task_through_the_algorithm_object():
    assert _train(25) > 3.0  # the mean episode return improves (it starts near -20)


def test_snapshot_and_restore_give_the_same_next_update():
    cfg = flat_config(steps_per_env=8, actor_hidden=(16,), critic_hidden=(16,), epochs=1,
                      minibatches=1)
    alg = AmpPpo(cfg, obs_dim=1, act_dim=1, num_envs=4)

    def one_iteration() -> dict:
        env = PointToOrigin(4, 1)
        obs = env.obs()
        for _ in range(cfg.runner.steps_per_env):
            obs, r, done, timeout = env.step(alg.act(obs))
            alg.process_step(r, done, timeout)
        alg.finish_rollout(obs)
        return alg.update()

    snap = alg.snapshot()
    first = one_iteration()
    alg.restore(snap)
    assert one_iteration() == first


def test_bench_ppo_runs_both_algorithms_on_a_gymnasium_task(tmp_path):
    """`hmimic bench ppo` end to end at a tiny size: one rollout each, one evaluation."""
    from typer.testing import CliRunner

    from hmimic.cli.main import app

    res = CliRunner().invoke(app, ["bench", "ppo", "--task", "Hopper-v5", "--seeds", "1",
                                   "--steps", "2048", "--every", "2048", "--episodes", "1",
                                   "--jobs", "1", "-o", str(tmp_path / "b"), "--summary",
                                   str(tmp_path / "s.json")])
    assert res.exit_code == 0, res.output
    import json

    rows = json.loads((tmp_path / "s.json").read_text())["table"]
    assert {(r["algo"], r["variant"]) for r in rows} == {("hmimic", "fixed"), ("sb3", "sb3")}
    assert all(r["samples"] == 2048 and np.isfinite(r["median"]) for r in rows)
    assert (tmp_path / "b" / "curves.png").stat().st_size > 5000


def test_centred_style_reward_offset_follows_the_chosen_running_mean():
    def alg_for(**kw) -> AmpPpo:
        return AmpPpo(flat_config(actor_hidden=(8,), critic_hidden=(8,), **kw), obs_dim=1,
                      act_dim=1, num_envs=2)
    plain = alg_for()
    plain.d_ref_mean, plain.d_gen_mean = 6.0, -5.0
    assert plain.style_offset() == 0.0
    ref = alg_for(centered_style_reward=True)
    ref.d_ref_mean, ref.d_gen_mean = 6.0, -5.0
    assert ref.style_offset() == 6.0
    pol = alg_for(centered_style_reward=True, style_center="policy")
    pol.d_ref_mean, pol.d_gen_mean = 6.0, -5.0
    assert pol.style_offset() == -5.0
    again = alg_for(centered_style_reward=True, style_center="policy")
    again.load_state_dict(pol.state_dict())  # the running means travel with checkpoints
    assert (again.d_ref_mean, again.d_gen_mean) == (6.0, -5.0)


def test_standardised_style_reward_grades_d_in_the_policys_own_spreads():
    """style_standardize: r^S = exp(min((D - D_gen mean) / D_gen std, cap)), hand-computed from
    the critic's own output; the running std travels with checkpoints; it needs a centred D."""
    import pytest
    import torch
    from pydantic import ValidationError

    def alg_for(**kw) -> AmpPpo:
        return AmpPpo(flat_config(actor_hidden=(8,), critic_hidden=(8,),
                                  motion_critic_hidden=(8,), **kw), obs_dim=1, act_dim=1,
                      num_envs=2, style_dim=3)

    kw = {"centered_style_reward": True, "style_center": "policy", "style_max_logit": 2.0}
    alg = alg_for(style_standardize=True, **kw)
    alg.d_gen_mean, alg.d_gen_std = -5.0, 4.0
    x = np.random.default_rng(0).normal(size=(16, alg.dim_x))
    with torch.no_grad():
        d = alg.critic(torch.as_tensor(x, dtype=torch.float32)).numpy()
    want = np.exp(np.minimum((d + 5.0) / 4.0, 2.0))
    np.testing.assert_allclose(alg.style_reward(x).numpy(), want, rtol=1e-5)
    plain = alg_for(**kw)  # unstandardised: the same D, steps of e per unit of D
    plain.d_gen_mean = -5.0
    np.testing.assert_allclose(plain.style_reward(x).numpy(), np.exp(np.minimum(d + 5.0, 2.0)),
                               rtol=1e-5)
    again = alg_for(style_standardize=True, **kw)
    again.load_state_dict(alg.state_dict())
    assert again.d_gen_std == 4.0
    with pytest.raises(ValidationError, match="centered_reward"):
        flat_config(style_standardize=True)
