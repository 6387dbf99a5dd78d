"""Data-parallel PPO (issue 42): one update of 2 ranks x E samples (gloo, 2 processes on CPU)
equals one update of 1 rank x 2E samples on the same data and minibatch partition, to 1e-6;
and the single-process path is the one-process code (Comm() reduces nothing)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import torch
import torch.distributed as dist
import torch.multiprocessing as mp

from hmimic.rl.distributed import Comm, TorchComm
from hmimic.rl.networks import ActorCritic
from hmimic.rl.ppo import ppo_update
from hmimic.rl.storage import Batch
from tests.rl.params import ppo_params

OBS, ACT, MINIBATCHES, PER_RANK = 6, 3, 2, 32  # samples per rank and minibatch


class Fixed:
    """A storage whose minibatches are given (the partition the test compares)."""

    def __init__(self, batches: list[Batch]):
        self.batches = batches

    def minibatches(self, num: int, generator: torch.Generator):
        assert num == len(self.batches)
        yield from self.batches


def _data(seed: int = 0) -> list[list[Batch]]:
    """For each minibatch, each rank's half of it: [rank][minibatch]."""
    g = torch.Generator().manual_seed(seed)
    ac = _model()
    out: list[list[Batch]] = [[], []]
    for _ in range(MINIBATCHES):
        for r in range(2):
            obs = torch.randn(PER_RANK, OBS, generator=g)
            act = torch.randn(PER_RANK, ACT, generator=g)
            with torch.no_grad():
                lp = ac.log_prob(ac.actor(obs), act)
                v = ac.value(obs)
            ret = v + torch.randn(PER_RANK, generator=g)
            adv = torch.randn(PER_RANK, generator=g) * 2.0 + 0.5
            out[r].append(Batch(obs, act, lp + 0.05 * torch.randn(PER_RANK, generator=g), v,
                                ret, adv))
    return out


def _model() -> ActorCritic:
    torch.manual_seed(0)
    return ActorCritic(OBS, ACT, (16,), (16,), 0.5, init="orthogonal")


def _update(batches: list[Batch], comm: Comm) -> tuple[dict, dict]:
    ac = _model()
    opt = torch.optim.SGD(ac.parameters(), lr=0.05)  # scale-sensitive, unlike Adam
    # no clipping and plain SGD: both would hide a gradient of the wrong scale
    p = ppo_params(epochs=2, minibatches=MINIBATCHES, value_clip=0.2, max_grad_norm=1e9)
    stats = ppo_update(ac, opt, Fixed(batches), p, torch.Generator(), comm=comm)
    return {k: v.detach().clone() for k, v in ac.state_dict().items()}, stats


def _rank(rank: int, init: str, out: str) -> None:
    dist.init_process_group("gloo", init_method=init, rank=rank, world_size=2)
    torch.set_num_threads(1)
    params, stats = _update(_data()[rank], TorchComm())
    if rank == 0:
        torch.save({"params": params, "stats": stats}, out)
    dist.destroy_process_group()


def _merged() -> list[Batch]:
    halves = _data()
    return [Batch(*(None if a is None else torch.cat([a, b])
                    for a, b in zip(h0, h1, strict=True)))
            for h0, h1 in zip(halves[0], halves[1], strict=True)]


def test_two_ranks_update_as_one_process_over_both_halves():
    torch.set_num_threads(1)
    single, single_stats = _update(_merged(), Comm())
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "rank0.pt")
        os.environ.pop("WORLD_SIZE", None)
        mp.spawn(_rank, args=(f"file://{tmp}/store", out), nprocs=2, join=True)
        two = torch.load(out)
    for k, v in single.items():
        torch.testing.assert_close(two["params"][k], v, atol=1e-6, rtol=1e-6, msg=k)
    for k in ("surrogate", "value_loss", "kl", "lr"):
        assert abs(two["stats"][k] - single_stats[k]) <= 1e-6 * max(1.0, abs(single_stats[k]))
    assert any((single[k] != _model().state_dict()[k]).any() for k in single)  # it learned


def test_one_process_is_not_reduced():
    c = Comm()
    x = torch.randn(10)
    assert not c.distributed and c.mean(x) is x
    torch.testing.assert_close(c.normalize(x), (x - x.mean()) / (x.std() + 1e-8))


def _moments_rank(rank: int, init: str, out: str) -> None:
    from hmimic.rl.algorithm import ReturnScaler
    from hmimic.rl.networks import Normalizer

    dist.init_process_group("gloo", init_method=init, rank=rank, world_size=2)
    torch.set_num_threads(1)
    x, r = _halves()
    norm, scaler = Normalizer(OBS), ReturnScaler(len(r[rank]) // 2, 0.99)
    for i in range(2):  # two batches, merged into the running moments
        norm.update(x[rank][i], TorchComm())
    scaled = [scaler.scale(r[rank][j::2].numpy(), np.zeros(len(r[rank]) // 2, bool), TorchComm())
              for j in range(2)]
    if rank == 0:
        torch.save({"mean": norm.mean, "var": norm.var, "count": norm.count,
                    "scaled": scaled[-1], "ret_var": scaler.var}, out)
    dist.destroy_process_group()


def _halves() -> tuple[list[list[torch.Tensor]], list[torch.Tensor]]:
    g = torch.Generator().manual_seed(1)
    x = [[torch.randn(8 + 4 * r, OBS, generator=g) * (r + 1) + r for _ in range(2)]
         for r in range(2)]
    return x, [torch.randn(16, generator=g, dtype=torch.float64) for _ in range(2)]


def test_the_normalisers_see_every_ranks_batch():
    """The observation normaliser's and the return scaler's moments over 2 ranks equal one
    process's over both ranks' batches (unequal batch sizes per rank for the normaliser)."""
    from hmimic.rl.algorithm import ReturnScaler
    from hmimic.rl.networks import Normalizer

    x, r = _halves()
    norm = Normalizer(OBS)
    for i in range(2):
        norm.update(torch.cat([x[0][i], x[1][i]]))
    scaler = ReturnScaler(16, 0.99)
    both = [np.concatenate([r[0][j::2].numpy(), r[1][j::2].numpy()]) for j in range(2)]
    scaled = [scaler.scale(b, np.zeros(16, bool)) for b in both]
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "rank0.pt")
        os.environ.pop("WORLD_SIZE", None)
        mp.spawn(_moments_rank, args=(f"file://{tmp}/store", out), nprocs=2, join=True)
        two = torch.load(out, weights_only=False)
    torch.testing.assert_close(two["mean"], norm.mean, atol=1e-6, rtol=1e-6)
    torch.testing.assert_close(two["var"], norm.var, atol=1e-6, rtol=1e-6)
    assert float(two["count"]) == float(norm.count) == 40
    np.testing.assert_allclose(two["scaled"], scaled[-1][:8], rtol=1e-12)
    assert abs(two["ret_var"] - scaler.var) <= 1e-12 * scaler.var


def test_a_non_finite_loss_on_any_rank_raises_on_every_rank():
    """A rank whose own loss is finite raises too when another rank's is not (all roll back
    together; one raising alone would leave the others waiting in the next all-reduce)."""
    import pytest

    from hmimic.rl.algorithm import check_finite

    class OtherRankSawNan(Comm):
        world = 2

        def any(self, flag: bool) -> bool:
            return True

    check_finite(Comm(), True, "PPO loss")  # one process, finite: nothing
    with pytest.raises(FloatingPointError, match="critic loss is not finite$"):
        check_finite(Comm(), False, "critic loss")
    with pytest.raises(FloatingPointError, match="PPO loss is not finite on another rank"):
        check_finite(OtherRankSawNan(), True, "PPO loss")
