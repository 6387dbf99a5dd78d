"""Rollout storage (T steps x N environments) and generalised advantage estimation."""

from __future__ import annotations

from collections.abc import Iterator
from typing import NamedTuple

import torch


class Batch(NamedTuple):
    obs: torch.Tensor
    actions: torch.Tensor
    log_probs: torch.Tensor
    values: torch.Tensor
    returns: torch.Tensor
    advantages: torch.Tensor
    critic_obs: torch.Tensor | None = None  # the value function's input, if not `obs`


def gae(rewards: torch.Tensor, values: torch.Tensor, dones: torch.Tensor,
        last_values: torch.Tensor, gamma: float, lam: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Advantages and returns, (T, N) each.

    delta_t = r_t + gamma V(s_{t+1}) (1 - done_t) - V(s_t)
    A_t = delta_t + gamma lam (1 - done_t) A_{t+1};  returns = A + V.
    Time-outs are bootstrapped by the caller (r_t += gamma V(s_t) on a time-out).
    """
    t_max = rewards.shape[0]
    adv = torch.zeros_like(rewards)
    next_adv = torch.zeros_like(last_values)
    next_value = last_values
    for t in reversed(range(t_max)):
        not_done = 1.0 - dones[t]
        delta = rewards[t] + gamma * next_value * not_done - values[t]
        next_adv = delta + gamma * lam * not_done * next_adv
        adv[t] = next_adv
        next_value = values[t]
    return adv, adv + values


class RolloutStorage:
    def __init__(self, steps: int, n: int, obs_dim: int, act_dim: int, device: torch.device,
                 critic_obs_dim: int = 0):
        z = lambda *s: torch.zeros(*s, device=device)  # noqa: E731
        self.obs, self.actions = z(steps, n, obs_dim), z(steps, n, act_dim)
        self.critic_obs = z(steps, n, critic_obs_dim) if critic_obs_dim else None
        self.log_probs, self.values = z(steps, n), z(steps, n)
        self.rewards, self.dones = z(steps, n), z(steps, n)
        self.advantages, self.returns = z(steps, n), z(steps, n)
        self.step = 0

    def add(self, obs, actions, log_probs, values, rewards, dones, critic_obs=None) -> None:
        i = self.step
        self.obs[i], self.actions[i], self.log_probs[i] = obs, actions, log_probs
        if self.critic_obs is not None:
            self.critic_obs[i] = critic_obs
        self.values[i], self.rewards[i], self.dones[i] = values, rewards, dones
        self.step += 1

    def finish(self, last_values: torch.Tensor, gamma: float, lam: float) -> None:
        self.advantages, self.returns = gae(self.rewards, self.values, self.dones, last_values,
                                            gamma, lam)
        self.step = 0

    def minibatches(self, num: int, generator: torch.Generator) -> Iterator[Batch]:
        flat = lambda x: x.reshape(-1, *x.shape[2:])  # noqa: E731
        data = [flat(x) for x in (self.obs, self.actions, self.log_probs, self.values,
                                  self.returns, self.advantages)]
        if self.critic_obs is not None:
            data.append(flat(self.critic_obs))
        n = data[0].shape[0]
        perm = torch.randperm(n, generator=generator, device="cpu").to(data[0].device)
        size = n // num
        for k in range(num):
            idx = perm[k * size:(k + 1) * size]
            yield Batch(*(d[idx] for d in data))
