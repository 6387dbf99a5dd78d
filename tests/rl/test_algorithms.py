"""PPO pieces and the motion-critic losses on hand-computed cases."""

import math

import numpy as np
import pytest
import torch
from torch import nn

from hmimic.rl.critic import critic_loss, gradient_penalty, style_reward
from hmimic.rl.networks import ActorCritic, Normalizer
from hmimic.rl.storage import gae
from tests.rl.params import critic_params


def test_gae_hand_computed():
    # One env, 3 steps, gamma = 0.5, lambda = 0.5, values 1, 2, 3, last value 4,
    # rewards 1, 1, 1, the episode ends after step 2 (done at t = 1).
    # t = 2: delta = 1 + 0.5 * 4 - 3 = 0;          A2 = 0
    # t = 1: done -> delta = 1 + 0 - 2 = -1;       A1 = -1 (no bootstrap across the end)
    # t = 0: delta = 1 + 0.5 * 2 - 1 = 1;          A0 = 1 + 0.25 * (-1) = 0.75
    r = torch.tensor([[1.0], [1.0], [1.0]])
    v = torch.tensor([[1.0], [2.0], [3.0]])
    d = torch.tensor([[0.0], [1.0], [0.0]])
    adv, ret = gae(r, v, d, torch.tensor([4.0]), 0.5, 0.5)
    torch.testing.assert_close(adv[:, 0], torch.tensor([0.75, -1.0, 0.0]))
    torch.testing.assert_close(ret, adv + v)


class Linear(nn.Module):
    """D(x) = w . x, gradient norm |w| everywhere."""

    def __init__(self, w):
        super().__init__()
        self.w = nn.Parameter(torch.tensor(w, dtype=torch.float32))

    def forward(self, x):
        return x @ self.w


def test_gradient_penalty_on_a_linear_critic():
    x = torch.randn(16, 2)
    for w, two, one in (([3.0, 4.0], 16.0, 16.0), ([0.3, 0.4], 0.25, 0.0)):
        gp, norm = gradient_penalty(Linear(w), x, one_sided=False)
        assert float(gp.detach()) == pytest.approx(two)  # (|w| - 1)^2 with |w| = 5 or 0.5
        torch.testing.assert_close(norm, torch.full((16,), math.hypot(*w)))
        gp1, _ = gradient_penalty(Linear(w), x, one_sided=True)
        assert float(gp1.detach()) == pytest.approx(one)  # max(0, |w| - 1)^2


def test_losses_on_known_inputs():
    crit = Linear([1.0, 0.0])  # D = x_0, |grad| = 1
    ref = torch.tensor([[2.0, 0.0], [4.0, 0.0]])  # D_r = 2, 4
    gen = torch.tensor([[-1.0, 0.0], [1.0, 0.0]])  # D_g = -1, 1
    loss, s = critic_loss(crit, ref, gen, critic_params(loss="wgan", gp_weight=10.0))
    assert float(loss) == pytest.approx(-3.0 + 0.0)  # -E D_r + E D_g, no penalty at |grad| 1
    loss, s = critic_loss(crit, ref, gen, critic_params(loss="wgan-sb", eta=0.3))
    expected = -(math.tanh(0.6) + math.tanh(1.2)) / 2 + (math.tanh(-0.3) + math.tanh(0.3)) / 2
    assert float(loss) == pytest.approx(expected, rel=1e-6)
    assert s["critic_gap"] == pytest.approx(3.0)
    loss, _ = critic_loss(crit, ref, gen, critic_params(loss="lsgan", gp_weight=2.0))
    # E(D_r - 1)^2 = (1 + 9)/2 = 5;  E(D_g + 1)^2 = (0 + 4)/2 = 2;  w/2 E|grad|^2 = 1
    assert float(loss) == pytest.approx(5 + 2 + 1)
    loss, _ = critic_loss(crit, ref, gen, critic_params(loss="bce", gp_weight=0.0))
    sp = lambda z: math.log1p(math.exp(z))  # noqa: E731  softplus
    expected = (sp(-2) + sp(-4)) / 2 + (sp(-1) + sp(1)) / 2
    assert float(loss) == pytest.approx(expected, rel=1e-6)


def test_soft_boundary_terms_are_bounded():
    crit = Linear([1000.0, 0.0])
    ref, gen = torch.randn(64, 2) * 100, torch.randn(64, 2) * 100
    _, s = critic_loss(crit, ref, gen, critic_params(loss="wgan-sb", gp_weight=0.0))
    assert abs(s["critic_main"]) <= 2.0
    _, s = critic_loss(crit, ref, gen, critic_params(loss="wgan", gp_weight=0.0))
    assert abs(s["critic_main"]) > 2.0  # the plain W-1 loss is not


def test_style_rewards():
    d = torch.tensor([-2.0, 0.0, 1.0, 50.0])
    torch.testing.assert_close(style_reward(d, critic_params(loss="wgan-sb"))[:3],
                               torch.exp(d[:3]))
    assert torch.isfinite(style_reward(d, critic_params(loss="wgan"))).all()
    ls = style_reward(d, critic_params(loss="lsgan"))
    torch.testing.assert_close(ls, torch.tensor([0.0, 0.75, 1.0, 0.0]))
    centred = style_reward(torch.tensor([-6.0, -4.0]), critic_params(), offset=-5.0)
    torch.testing.assert_close(centred, torch.exp(torch.tensor([-1.0, 1.0])))
    b = style_reward(torch.tensor([0.0]), critic_params(loss="bce"))
    assert float(b) == pytest.approx(math.log(2))


def test_a_centred_reward_is_refused_where_it_would_not_rise_with_d():
    """lsgan pays most at D = 1 and less on either side: shifting D by the policy's mean would
    pay reference-like samples less than average ones, so the config refuses it."""
    from pydantic import ValidationError

    from tests.rl.params import flat_config

    with pytest.raises(ValidationError, match="lsgan"):
        flat_config(loss="lsgan", centered_style_reward=True)
    for loss in ("bce", "wgan", "wgan-sb"):  # monotone in D: a shift keeps the order
        d = torch.linspace(-3, 3, 7)
        r = style_reward(d, critic_params(loss=loss), offset=-1.0)
        assert flat_config(loss=loss, centered_style_reward=True).critic.centered_reward
        assert bool((r[1:] >= r[:-1]).all())


def test_normalizer_matches_numpy():
    rng = np.random.default_rng(0)
    a, b = rng.normal(2, 3, (100, 4)), rng.normal(-1, 0.5, (50, 4))
    n = Normalizer(4)
    n.update(torch.tensor(a, dtype=torch.float32))
    n.update(torch.tensor(b, dtype=torch.float32))
    allx = np.concatenate([a, b])
    np.testing.assert_allclose(n.mean.numpy(), allx.mean(0), rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(n.var.numpy(), allx.var(0), rtol=1e-4)


def test_normalizer_cache_follows_updates_and_loads():
    n = Normalizer(3)
    x = torch.tensor([[1.0, 2.0, 0.0], [3.0, 4.0, 4.0]])
    before = n(x)  # unit variance, zero mean: identity (within the clip)
    torch.testing.assert_close(before, x)
    n.update(x)
    after = n(x)  # mean (2, 3, 2), std (1, 1, 2): every entry becomes -1 or +1
    torch.testing.assert_close(after, torch.tensor([[-1.0] * 3, [1.0] * 3]), atol=1e-4, rtol=0)
    fresh = Normalizer(3)
    fresh(x)  # fills its cache with the identity
    fresh.load_state_dict(n.state_dict())
    torch.testing.assert_close(fresh(x), after)


def test_gaussian_helpers_match_torch_distributions():
    torch.manual_seed(0)
    ac = ActorCritic(10, 4, (16,), (16,), init_std=0.3)
    with torch.no_grad():
        ac.log_std += torch.tensor([0.1, -0.2, 0.3, 0.0])
    obs, act = torch.randn(7, 10), torch.randn(7, 4)
    ref = torch.distributions.Normal(ac.actor(obs), ac.log_std.exp())
    torch.testing.assert_close(ac.log_prob(ac.actor(obs), act), ref.log_prob(act).sum(-1))
    torch.testing.assert_close(ac.entropy(), ref.entropy().sum(-1)[0])


@pytest.mark.slow
def test_compiled_ppo_loss_matches_eager():
    from hmimic.rl.ppo import ppo_loss
    from hmimic.rl.storage import Batch

    torch.manual_seed(0)
    ac = ActorCritic(6, 2, (8,), (8,), init_std=0.5)
    obs, act = torch.randn(32, 6), torch.randn(32, 2)
    with torch.no_grad():
        old = ac.log_prob(ac.actor(obs), act) + 0.1 * torch.randn(32)
    b = Batch(obs, act, old, torch.randn(32), torch.randn(32), torch.randn(32))
    eager = ppo_loss(ac, b, 0.2, 1.0, 0.01)
    compiled = torch.compile(ppo_loss)(ac, b, 0.2, 1.0, 0.01)
    for e, c in zip(eager, compiled, strict=True):
        torch.testing.assert_close(c, e, rtol=1e-5, atol=1e-6)


def test_ppo_loss_hand_computed():
    """Two samples, advantages (1, -1) -> normalised (+-1/sqrt(2)), ratios (1.5, 0.5):
    min(r A, clip(r, 0.8, 1.2) A) = (1.2 / sqrt 2, -0.8 / sqrt 2); surrogate = -0.2 / sqrt 2.
    Returns V + (0.1, -0.3) with the stored values equal to V: value loss (0.01 + 0.09) / 2."""
    from hmimic.rl.ppo import ppo_loss
    from hmimic.rl.storage import Batch

    torch.manual_seed(0)
    ac = ActorCritic(3, 2, (4,), (4,), init_std=0.5)
    obs, act = torch.randn(2, 3), torch.randn(2, 2)
    with torch.no_grad():
        lp, v = ac.log_prob(ac.actor(obs), act), ac.value(obs)
    old = lp - torch.log(torch.tensor([1.5, 0.5]))
    b = Batch(obs, act, old, v, v + torch.tensor([0.1, -0.3]), torch.tensor([1.0, -1.0]))
    loss, surrogate, value_loss, entropy, kl = ppo_loss(ac, b, 0.2, 1.0, 0.0)
    assert float(surrogate) == pytest.approx(-0.2 / math.sqrt(2), rel=1e-4)
    assert float(value_loss) == pytest.approx(0.05, rel=1e-4)
    assert float(loss) == pytest.approx(float(surrogate) + 0.05, rel=1e-4)
    # k3 estimate of KL(old || new): mean((r - 1) - log r), r = new / old = (1.5, 0.5)
    r = torch.tensor([1.5, 0.5])
    assert float(kl) == pytest.approx(float(((r - 1) - torch.log(r)).mean()), rel=1e-4)


def test_value_clip_none_is_the_plain_squared_error_and_a_clip_limits_the_step():
    from hmimic.rl.ppo import ppo_loss
    from hmimic.rl.storage import Batch

    torch.manual_seed(1)
    ac = ActorCritic(3, 1, (8,), (8,), init_std=0.5)
    obs, act = torch.randn(16, 3), torch.randn(16, 1)
    with torch.no_grad():
        v = ac.value(obs)
        old = ac.log_prob(ac.actor(obs), act)
    returns = v + 100.0  # far away, as raw returns are for an unnormalised reward
    b = Batch(obs, act, old, v - 5.0, returns, torch.randn(16))
    plain = ppo_loss(ac, b, 0.2, 1.0, 0.0, None)[2]
    torch.testing.assert_close(plain, ((v - returns) ** 2).mean())
    # clipped: max(unclipped, clipped) where the clipped prediction stays within 0.2 of the
    # stored value (v - 5): its error is about 104.8 instead of 100
    clipped = ppo_loss(ac, b, 0.2, 1.0, 0.0, 0.2)[2]
    assert float(clipped) == pytest.approx(104.8**2, rel=1e-4)


def test_return_scaler_divides_by_the_running_return_std():
    from hmimic.rl.algorithm import ReturnScaler

    s = ReturnScaler(n=2, gamma=0.5)
    rng = np.random.default_rng(0)
    rets, out = [], []
    ret = np.zeros(2)
    for _ in range(400):
        r = rng.normal(3.0, 1.0, 2)
        ret = ret * 0.5 + r
        rets.append(ret.copy())
        out.append(s.scale(r, np.zeros(2, dtype=bool)))
    std = np.std(np.concatenate(rets))
    assert np.sqrt(s.var) == pytest.approx(std, rel=0.01)
    np.testing.assert_allclose(out[-1], r / np.sqrt(s.var), rtol=1e-6)
    s.scale(np.ones(2), np.array([True, False]))
    assert s.ret[0] == 0.0 and s.ret[1] != 0.0  # a done environment's return restarts


def test_timeout_bootstraps_from_the_final_observation():
    from hmimic.rl.algorithm import AmpPpo
    from tests.rl.params import flat_config

    cfg = flat_config(steps_per_env=1, actor_hidden=(8,), critic_hidden=(8,),
                      timeout_bootstrap="final", gamma=0.9, normalize_returns=False)
    alg = AmpPpo(cfg, obs_dim=2, act_dim=1, num_envs=2)
    obs, final = np.zeros((2, 2)), np.array([[1.0, 2.0], [3.0, 4.0]])
    alg.act(obs)
    with torch.no_grad():
        v_final = alg.ac.value(alg.obs_norm(alg.t(final)))
    alg.process_step(np.array([1.0, 1.0]), np.array([True, True]), np.array([True, False]),
                     final)
    stored = alg.storage.rewards[0]
    assert float(stored[0]) == pytest.approx(1.0 + 0.9 * float(v_final[0]), rel=1e-6)
    assert float(stored[1]) == pytest.approx(1.0)  # terminated, not timed out: no bootstrap


def test_orthogonal_init():
    ac = ActorCritic(8, 4, (16, 16), (16,), init_std=1.0, init="orthogonal")
    w = ac.actor[0].weight.detach()  # (16, 8): orthonormal columns x sqrt(2)
    torch.testing.assert_close(w.T @ w, 2.0 * torch.eye(8), atol=1e-5, rtol=0)
    assert float(ac.actor[-1].weight.abs().max()) < 0.05  # the policy output starts near 0
    assert all(float(m.bias.abs().max()) == 0.0 for m in ac.critic if hasattr(m, "bias"))
