"""Networks: ELU MLPs, a Gaussian actor-critic, and an empirical observation normaliser."""

from __future__ import annotations

import torch
from torch import nn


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

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        b = float(x.shape[0])
        if b == 0:
            return
        mean, var = x.mean(0), x.var(0, unbiased=False)
        total = self.count + b
        delta = mean - self.mean
        self.mean += delta * b / total
        self.var = (self.var * self.count + var * b + delta**2 * self.count * b / total) / total
        self.count = total

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.clamp((x - self.mean) / torch.sqrt(self.var + self.eps), -self.clip,
                           self.clip)


class ActorCritic(nn.Module):
    """Gaussian policy with a state-independent log-std, and a value function."""

    def __init__(self, obs_dim: int, act_dim: int, actor_hidden: tuple[int, ...],
                 critic_hidden: tuple[int, ...], init_std: float):
        super().__init__()
        self.actor = mlp(obs_dim, actor_hidden, act_dim)
        self.critic = mlp(obs_dim, critic_hidden, 1)
        self.log_std = nn.Parameter(torch.full((act_dim,), float(torch.log(torch.tensor(
            init_std)))))

    def distribution(self, obs: torch.Tensor) -> torch.distributions.Normal:
        return torch.distributions.Normal(self.actor(obs), self.log_std.exp().expand(
            obs.shape[0], -1))

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(obs).squeeze(-1)
