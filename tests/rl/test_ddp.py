"""Data-parallel PPO (issue 42): one update of 2 ranks x E samples (gloo, 2 processes on CPU)
equals one update of 1 rank x 2E samples on the same data and minibatch partition, to 1e-6;
and the single-process path is the one-process code (Comm() reduces nothing)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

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
