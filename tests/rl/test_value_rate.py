"""The value function on its own fixed Adam rate (value_learning_rate): the KL rule steps the
policy's groups only, the groups cover every parameter once in the order the optimiser's state
is indexed by, and a snapshot of such a run restores."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hmimic.rl.algorithm import AmpPpo, param_groups
from hmimic.rl.networks import ActorCritic
from hmimic.rl.ppo import _adapt_lr
from tests.rl.params import flat_config, ppo_params


def _ac() -> ActorCritic:
    return ActorCritic(3, 2, (8,), (8,), 0.5)


def test_groups_cover_every_parameter_once_in_named_order():
    ac = _ac()
    groups = param_groups(ac, 1e-3, 5e-4)
    order = [id(p) for g in groups for p in g["params"]]
    assert order == [id(p) for _, p in ac.named_parameters()]
    assert [g["adaptive"] for g in groups] == [True, True, False]
    shared = param_groups(ac, 1e-3, None)
    assert len(shared) == 1 and len(shared[0]["params"]) == len(order)


@pytest.mark.parametrize("kl, factor", [(0.05, 1 / 1.5), (0.001, 1.5), (0.01, 1.0)])
def test_kl_rule_steps_the_policy_rate_and_keeps_the_value_rate(kl, factor):
    opt = torch.optim.Adam(param_groups(_ac(), 1e-3, 5e-4))
    _adapt_lr(opt, kl, ppo_params(desired_kl=0.01))
    lrs = [g["lr"] for g in opt.param_groups]
    assert lrs == pytest.approx([1e-3 * factor, 1e-3 * factor, 5e-4])


def test_shared_rate_follows_the_kl_rule():
    opt = torch.optim.Adam(param_groups(_ac(), 1e-3, None))
    _adapt_lr(opt, 0.05, ppo_params(desired_kl=0.01))
    assert opt.param_groups[0]["lr"] == pytest.approx(1e-3 / 1.5)


def _rollout(alg: AmpPpo, rng: np.random.Generator) -> dict[str, float]:
    for _ in range(alg.cfg.runner.steps_per_env):
        a = alg.act(rng.normal(size=(4, 3)))
        alg.process_step(-np.abs(a).sum(1), np.zeros(4, bool), np.zeros(4, bool))
    alg.finish_rollout(rng.normal(size=(4, 3)))
    return alg.update()


def test_value_rate_stays_through_updates_and_a_snapshot_restores():
    cfg = flat_config(steps_per_env=8, actor_hidden=(16,), critic_hidden=(16,), epochs=2,
                      minibatches=2, learning_rate=1e-3, value_learning_rate=3e-4)
    alg = AmpPpo(cfg, obs_dim=3, act_dim=2, num_envs=4)
    rng = np.random.default_rng(0)
    for _ in range(3):
        m = _rollout(alg, rng)
    assert alg.opt.param_groups[2]["lr"] == 3e-4
    assert m["ppo/lr"] == alg.opt.param_groups[0]["lr"] == alg.opt.param_groups[1]["lr"]
    assert m["ppo/lr"] != 1e-3  # the KL rule moved the policy's rate
    lrs = [g["lr"] for g in alg.opt.param_groups]
    snap = alg.snapshot()
    first = _rollout(alg, np.random.default_rng(1))
    alg.restore(snap)
    assert [g["lr"] for g in alg.opt.param_groups] == lrs
    assert _rollout(alg, np.random.default_rng(1)) == first


def test_model_card_names_a_fixed_value_rate_only_where_set():
    from hmimic.eval.card import value_rate as _value_rate

    assert _value_rate({"value_learning_rate": 5e-4}) == " (value function: fixed 0.0005)"
    assert _value_rate({"value_learning_rate": None}) == _value_rate({}) == ""
