"""Data-parallel training's reductions (issue 42): one rank per device, each with its own
environments; the update averages what a single process would compute over all of them.

`Comm()` is the single process: `distributed` is False and callers keep their one-process
code path, bit for bit. `TorchComm` wraps an initialised torch.distributed group (gloo on CPU,
nccl on CUDA; `from_env` joins the group torchrun describes in WORLD_SIZE / RANK / MASTER_*)."""

from __future__ import annotations

import os
from collections.abc import Iterable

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


def from_env(device: str = "cpu") -> Comm:
    """The group torchrun launched this process in (WORLD_SIZE > 1), else the single process."""
    if int(os.environ.get("WORLD_SIZE", "1")) <= 1:
        return Comm()
    if not dist.is_initialized():
        dist.init_process_group("nccl" if device.startswith("cuda") else "gloo")
    return TorchComm()
