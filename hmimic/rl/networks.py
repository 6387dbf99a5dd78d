"""Networks: ELU MLPs, a Gaussian actor-critic, and an empirical observation normaliser."""

from __future__ import annotations

import math

import torch
from torch import nn

from hmimic.rl.distributed import Comm

_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)


def mlp(in_dim: int, hidden: tuple[int, ...], out_dim: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    d = in_dim
    for h in hidden:
        layers += [nn.Linear(d, h), nn.ELU()]
        d = h
    layers.append(nn.Linear(d, out_dim))
    return nn.Sequential(*layers)


class Normalizer(nn.Module):
    """Running mean / variance of observations (parallel Welford), applied with clipping."""

    mean: torch.Tensor
    var: torch.Tensor
    count: torch.Tensor

    def __init__(self, dim: int, clip: float = 5.0, eps: float = 1e-8):
        super().__init__()
        self.clip, self.eps = clip, eps
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("var", torch.ones(dim))
        self.register_buffer("count", torch.tensor(0.0))
        self._inv_std: torch.Tensor | None = None  # cache, dropped whenever var changes

    @torch.no_grad()
    def update(self, x: torch.Tensor, comm: Comm | None = None) -> None:
        """Merge a batch's moments; with a distributed `comm` (hmimic.rl.distributed) the
        batch is every rank's, so the statistics stay the same on all of them."""
        if x.shape[0] == 0 and (comm is None or not comm.distributed):
            return
        b, mean, var = (comm or Comm()).moments(x)  # one process: this batch's own
        total = self.count + b
        delta = mean - self.mean
        self.mean += delta * b / total
        self.var = (self.var * self.count + var * b + delta**2 * self.count * b / total) / total
        self.count = total
        self._inv_std = None

    def _load_from_state_dict(self, *args, **kwargs) -> None:
        self._inv_std = None
        super()._load_from_state_dict(*args, **kwargs)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self._inv_std is None or self._inv_std.device != self.var.device:
            self._inv_std = torch.rsqrt(self.var + self.eps).detach()
        return torch.clamp((x - self.mean) * self._inv_std, -self.clip, self.clip)


class ActorCritic(nn.Module):
    """Gaussian policy with a state-independent log-std, and a value function."""

    def __init__(self, obs_dim: int, act_dim: int, actor_hidden: tuple[int, ...],
                 critic_hidden: tuple[int, ...], init_std: float, critic_extra_dim: int = 0,
                 init: str = "default"):
        super().__init__()
        self.actor = mlp(obs_dim, actor_hidden, act_dim)
        # critic_extra_dim > 0: an asymmetric critic that also sees privileged features
        self.critic = mlp(obs_dim + critic_extra_dim, critic_hidden, 1)
        self.log_std = nn.Parameter(torch.full((act_dim,), float(torch.log(torch.tensor(
            init_std)))))
        if init == "orthogonal":
            orthogonal_init(self.actor, 0.01)
            orthogonal_init(self.critic, 1.0)

    def distribution(self, obs: torch.Tensor) -> torch.distributions.Normal:
        return torch.distributions.Normal(self.actor(obs), self.log_std.exp().expand(
            obs.shape[0], -1), validate_args=False)

    def log_prob(self, mean: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Sum over action dimensions of the diagonal Gaussian log-density."""
        z = (actions - mean) * torch.exp(-self.log_std)
        return -(0.5 * z**2).sum(-1) - self.log_std.sum() - mean.shape[-1] * _LOG_SQRT_2PI

    def entropy(self) -> torch.Tensor:
        return self.log_std.sum() + self.log_std.shape[0] * (0.5 + _LOG_SQRT_2PI)

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(obs).squeeze(-1)


def orthogonal_init(net: nn.Sequential, out_gain: float) -> None:
    """Orthogonal weights (gain sqrt 2 for hidden layers, `out_gain` for the last), zero biases:
    the initialisation of the PPO implementations in common use (OpenAI baselines, SB3)."""
    linears = [m for m in net if isinstance(m, nn.Linear)]
    for i, m in enumerate(linears):
        nn.init.orthogonal_(m.weight, out_gain if i == len(linears) - 1 else math.sqrt(2.0))
        nn.init.zeros_(m.bias)


def widen_first_layer(state: dict[str, torch.Tensor], key: str, in_dim: int) -> bool:
    """Pad the input columns of `state[key]` (a Linear weight) with zeros up to `in_dim`: the
    network computes the same function and can learn to use the new inputs. True if padded."""
    w = state[key]
    if w.shape[1] >= in_dim:
        return False
    state[key] = torch.cat([w, w.new_zeros(w.shape[0], in_dim - w.shape[1])], dim=1)
    return True
