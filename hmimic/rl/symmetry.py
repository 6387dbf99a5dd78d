"""A left-right symmetry loss on the actor (mirror loss; Yu et al. 2018, "Learning symmetric and
low-energy locomotion"; Mittal et al. 2024 compare it with mirrored data augmentation).

The policy of a symmetric robot should answer the mirrored state with the mirrored action:
pi(M_o s) = M_a pi(s). The loss is the mean squared difference of the two sides over a PPO
minibatch, in policy action units, with gradients through both:

    L_sym = mean || mu(norm(M_o s)) - M_a(mu(norm(s))) ||^2

M_o and M_a are index / sign (gain, bias) maps from hmimic.sim.mirror (`observation_mirror`,
`action_mirror`). PPO stores normalised observations, so s is recovered through the running
normaliser (exact but where the normaliser clipped).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import torch
from numpy.typing import NDArray

from hmimic.rl.networks import ActorCritic, Normalizer
from hmimic.sim.mirror import action_mirror


@dataclass(frozen=True)
class MirrorMaps:
    """mirrored obs = obs_sign * obs[obs_index]; mirrored a = act_gain * a[act_index] +
    act_bias, where the action part follows from the joints' (index, sign) and the action
    mapping (`with_actions`: target = offset + scale * a)."""

    obs_index: torch.Tensor
    obs_sign: torch.Tensor
    joint_index: NDArray[np.intp]
    joint_sign: NDArray[np.float64]
    act_index: torch.Tensor
    act_gain: torch.Tensor
    act_bias: torch.Tensor

    @staticmethod
    def build(obs_index: NDArray[np.intp], obs_sign: NDArray[np.float64],
              joint_index: NDArray[np.intp], joint_sign: NDArray[np.float64],
              offset_q: NDArray[np.float64], scale_q: NDArray[np.float64],
              device: torch.device | str = "cpu") -> MirrorMaps:
        idx, gain, bias = action_mirror(joint_index, joint_sign, offset_q, scale_q)
        return MirrorMaps(_long(obs_index, device), _float(obs_sign, device), joint_index,
                          joint_sign, _long(idx, device), _float(gain, device),
                          _float(bias, device))

    def with_actions(self, offset_q: NDArray[np.float64], scale_q: NDArray[np.float64]
                     ) -> MirrorMaps:
        """The same maps for another action mapping (a checkpoint's)."""
        idx, gain, bias = action_mirror(self.joint_index, self.joint_sign, offset_q, scale_q)
        dev = self.obs_sign.device
        return dataclasses.replace(self, act_index=_long(idx, dev), act_gain=_float(gain, dev),
                                   act_bias=_float(bias, dev))

    def obs(self, raw: torch.Tensor) -> torch.Tensor:
        return raw[..., self.obs_index] * self.obs_sign

    def action(self, a: torch.Tensor) -> torch.Tensor:
        return a[..., self.act_index] * self.act_gain + self.act_bias


def _float(x: NDArray[np.float64], device: torch.device | str) -> torch.Tensor:
    return torch.as_tensor(np.asarray(x, dtype=float), dtype=torch.float32, device=device)


def _long(x: NDArray[np.intp], device: torch.device | str) -> torch.Tensor:
    return torch.as_tensor(np.asarray(x), dtype=torch.long, device=device)


def mirrored_normalized(o: torch.Tensor, norm: Normalizer, maps: MirrorMaps) -> torch.Tensor:
    """The normalised observation of the mirrored state, from a normalised observation."""
    std = torch.sqrt(norm.var + norm.eps)
    raw = o * std + norm.mean
    return torch.clamp((maps.obs(raw) - norm.mean) / std, -norm.clip, norm.clip)


def symmetry_loss(ac: ActorCritic, o: torch.Tensor, norm: Normalizer,
                  maps: MirrorMaps) -> torch.Tensor:
    """L_sym of normalised observations o (N, obs): mean over batch and joints."""
    mu = ac.actor(o)
    mu_m = ac.actor(mirrored_normalized(o, norm, maps))
    return ((mu_m - maps.action(mu)) ** 2).mean()
