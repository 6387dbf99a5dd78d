"""Data-parallel training's reductions (issue 42): one rank per device, each with its own
environments; the update averages what a single process would compute over all of them.

`Comm()` is the single process: `distributed` is False and callers keep their one-process
code path, bit for bit. What the ranks must agree on is reduced: gradients (before clipping),
advantage normalisation, the KL, the observation and return normalisers' batch moments, the
critic's running means of D, and when to stop; what each rank owns (its environments, action
noise, reference sampling, replay buffer) stays its own, seeded by `rank_seed`. `TorchComm`
wraps an initialised torch.distributed group (gloo on CPU, nccl on CUDA; `from_env` joins the
group torchrun describes in WORLD_SIZE / RANK / MASTER_*)."""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

import numpy as np
import torch
import torch.distributed as dist


class Comm:
    """One process: nothing to reduce."""

    world, rank = 1, 0

    @property
    def distributed(self) -> bool:
        return self.world > 1

    def mean(self, x: torch.Tensor) -> torch.Tensor:
        return x

    def mean_grads(self, params: Iterable[torch.nn.Parameter]) -> None:
        return None

    def normalize(self, x: torch.Tensor, eps: float = 1e-8) -> torch.Tensor:
        return (x - x.mean()) / (x.std() + eps)

    def moments(self, x: torch.Tensor) -> tuple[float, torch.Tensor, torch.Tensor]:
        """(count, mean, population variance) along dim 0 of every rank's x."""
        return float(x.shape[0]), x.mean(0), x.var(0, unbiased=False)

    def mean_float(self, v: float) -> float:
        return v

    def any(self, flag: bool) -> bool:
        """True when any rank's flag is (a stop that every rank takes together)."""
        return flag

    def gather(self, obj: Any) -> list[Any] | None:
        """Every rank's obj, in rank order, on rank 0 (None elsewhere)."""
        return [obj]

    def barrier(self) -> None:
        return None


def rank_seed(seed: int, rank: int) -> int:
    """A rank's own seed for its sampling streams and environments: rank 0 keeps `seed` (one
    process trains exactly as before), the others draw theirs from (seed, rank)."""
    if rank == 0:
        return seed
    return int(np.random.SeedSequence([seed, rank]).generate_state(1)[0] % 2**31)


class TorchComm(Comm):
    """Reductions over every rank of the default torch.distributed group."""

    def __init__(self) -> None:
        self.world, self.rank = dist.get_world_size(), dist.get_rank()

    def _sum(self, x: torch.Tensor) -> torch.Tensor:
        y = x.detach().clone()
        dist.all_reduce(y, op=dist.ReduceOp.SUM)
        return y

    def mean(self, x: torch.Tensor) -> torch.Tensor:
        """The mean over ranks of a per-rank mean (equal sample counts per rank)."""
        return self._sum(x) / self.world

    def mean_grads(self, params: Iterable[torch.nn.Parameter]) -> None:
        """Every gradient replaced by its mean over ranks (one flat all-reduce), before
        clipping: the gradient of the mean loss over all ranks' samples."""
        grads = [p.grad for p in params if p.grad is not None]
        if not grads:
            return
        flat = torch.cat([g.reshape(-1) for g in grads])
        dist.all_reduce(flat, op=dist.ReduceOp.SUM)
        flat /= self.world
        i = 0
        for g in grads:
            g.copy_(flat[i:i + g.numel()].view_as(g))
            i += g.numel()

    def normalize(self, x: torch.Tensor, eps: float = 1e-8) -> torch.Tensor:
        """(x - mean) / (std + eps) with the mean and (unbiased) std over every rank's x."""
        n = self._sum(torch.tensor(float(x.numel()), dtype=x.dtype, device=x.device))
        mean = self._sum(x.sum()) / n
        std = torch.sqrt(self._sum(((x - mean) ** 2).sum()) / (n - 1))
        return (x - mean) / (std + eps)


    def moments(self, x: torch.Tensor) -> tuple[float, torch.Tensor, torch.Tensor]:
        n = float(self._sum(torch.tensor(float(x.shape[0]), dtype=torch.float64)))
        mean = self._sum(x.sum(0)) / n
        var = self._sum(((x - mean) ** 2).sum(0)) / n
        return n, mean, var

    def mean_float(self, v: float) -> float:
        return float(self._sum(torch.tensor(v, dtype=torch.float64))) / self.world

    def any(self, flag: bool) -> bool:
        return bool(self._sum(torch.tensor(float(flag), dtype=torch.float64)) > 0)

    def gather(self, obj: Any) -> list[Any] | None:
        out: list[Any] | None = [None] * self.world if self.rank == 0 else None
        dist.gather_object(obj, out, dst=0)
        return out

    def barrier(self) -> None:
        dist.barrier()


def rank_device(device: str, comm: Comm) -> str:
    """A rank's device: `cuda` becomes cuda:LOCAL_RANK (one GPU per rank on a node); any
    other name (cpu, or an explicit cuda:N) stays."""
    if comm.distributed and device == "cuda":
        local = int(os.environ.get("LOCAL_RANK", comm.rank))
        torch.cuda.set_device(local)
        return f"cuda:{local}"
    return device


def from_env(device: str = "cpu") -> Comm:
    """The group torchrun launched this process in (WORLD_SIZE > 1), else the single process."""
    if int(os.environ.get("WORLD_SIZE", "1")) <= 1:
        return Comm()
    if not dist.is_initialized():
        dist.init_process_group("nccl" if device.startswith("cuda") else "gloo")
    return TorchComm()
