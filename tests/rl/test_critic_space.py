"""The gradient penalty in raw or normalised feature space, and the per-group separation
metric the trainer logs."""

from __future__ import annotations

import torch

from hmimic.rl.critic import MotionCritic, critic_loss, group_separation
from tests.rl.params import critic_params


def _linear_critic(dim: int, w: torch.Tensor, std: torch.Tensor) -> MotionCritic:
    c = MotionCritic(dim, ())  # no hidden layer: D(x) = w . (x - mean) / std + b
    with torch.no_grad():
        c.net[-1].weight[:] = w
        c.net[-1].bias.zero_()
        c.norm.var[:] = std**2
        c.norm.count.fill_(1.0)
    c.norm._inv_std = None
    return c


def test_gradient_penalty_is_taken_in_the_space_asked_for():
    """For a linear D the gradient is w / std in raw space and w in normalised space."""
    w, std = torch.tensor([[0.5, 2.0, 1.0]]), torch.tensor([0.1, 1.0, 10.0])
    c = _linear_critic(3, w, std)
    ref, gen = torch.randn(256, 3) * 0.01, torch.randn(256, 3) * 0.01  # inside the clip
    for space, grad in (("raw", w[0] / std), ("normalized", w[0])):
        _, st = critic_loss(c, ref, gen, critic_params(loss="wgan", gp_space=space),
                            torch.Generator().manual_seed(0))
        assert abs(st["grad_norm_mean"] - float(grad.norm())) < 1e-4, space
        _, st = critic_loss(c, ref, gen, critic_params(loss="lsgan", gp_space=space))
        assert abs(st["grad_norm_mean"] - float(grad.norm())) < 1e-4, space


def test_group_separation_finds_the_shifted_group():
    torch.manual_seed(0)
    c = MotionCritic(10, (8,))  # two frames of 5 features; groups index one frame
    ref, gen = torch.randn(512, 10), torch.randn(512, 10)
    gen[:, 5 + 3] += 2.0  # newest frame, feature 3 (group "b")
    gen[:, 0] += 5.0  # the older frame: not measured
    c.norm.update(torch.cat([ref, gen]))
    sep = group_separation(c, ref, gen, {"a": slice(0, 3), "b": slice(3, 5)})
    assert sep["b"] > 0.5 > 0.15 > sep["a"]


def test_latest_transitions_and_heldout_accuracy():
    from hmimic.rl.critic import TransitionBuffer, heldout_accuracy

    buf = TransitionBuffer(5, 1, torch.device("cpu"))
    buf.add(torch.arange(7.0)[:, None])  # wraps: holds 2..6, newest last
    assert buf.latest(3)[:, 0].tolist() == [4.0, 5.0, 6.0]
    assert buf.latest(9)[:, 0].tolist() == [2.0, 3.0, 4.0, 5.0, 6.0]
    c = _linear_critic(1, torch.tensor([[1.0]]), torch.tensor([1.0]))
    ref, gen = torch.full((10, 1), 2.0), torch.full((10, 1), -2.0)
    ref[0] = -3.0  # one reference sample on the policy's side
    assert abs(heldout_accuracy(c, ref, gen, "wgan-sb") - 0.95) < 1e-6
    assert abs(heldout_accuracy(c, ref, gen, "bce") - 0.95) < 1e-6
    assert abs(heldout_accuracy(c, gen, ref, "lsgan") - 0.05) < 1e-6
    # the two sides: every policy sample is called policy; the miss is one reference label's
    from hmimic.rl.critic import heldout_rates

    stand = torch.zeros(10, dtype=torch.bool)
    stand[:4] = True  # holds the misplaced sample
    groups = {"stand": stand, "walk": ~stand, "run": stand & False}
    r = heldout_rates(c, ref, gen, "wgan-sb", groups)
    assert r["heldout_policy_called_policy"] == 1.0 and r["heldout_ref_called_ref_walk"] == 1.0
    assert r["heldout_ref_called_ref_stand"] == 0.75 and "heldout_ref_called_ref_run" not in r
    assert abs(r["heldout_accuracy"] - 0.95) < 1e-6
    assert abs(r["heldout_auc"] - 0.9) < 1e-6  # the misplaced one ranks below all 10 policy
    # per label: stand's 4 frames hold the misplaced one (3 of 4 rank above every policy one)
    assert abs(r["heldout_auc_stand"] - 0.75) < 1e-6 and r["heldout_auc_walk"] == 1.0
    assert heldout_rates(c, gen, gen, "bce")["heldout_auc"] == 0.5  # all tied

