"""Deployment export: the actor with the observation normaliser folded in, as TorchScript and
ONNX, plus a JSON that is complete for deployment (`hmimic deploy` runs from it alone)."""

from __future__ import annotations

from typing import Any

import torch
from torch import nn

from hmimic.rl.networks import ActorCritic, Normalizer
from hmimic.sim.obs_terms import policy_spec
from hmimic.sim.spaces import GAIT_CLOCK

LAYOUT_SCHEMA = {"name": "hmimic.policy_layout", "version": 3}  # v3: fields carry a scale


class DeployedPolicy(nn.Module):
    """raw observation (policy_spec) -> target joint positions [rad] (deterministic mean)."""

    mean: torch.Tensor
    inv_std: torch.Tensor
    stand_q: torch.Tensor
    lo: torch.Tensor
    hi: torch.Tensor

    def __init__(self, ac: ActorCritic, norm: Normalizer, stand_q: torch.Tensor,
                 action_scale_q: torch.Tensor, q_lower: torch.Tensor, q_upper: torch.Tensor):
        super().__init__()
        self.actor: nn.Module = ac.actor
        self.register_buffer("mean", norm.mean.clone())
        self.register_buffer("inv_std", 1.0 / torch.sqrt(norm.var.clone() + norm.eps))
        self.clip = norm.clip
        self.register_buffer("stand_q", stand_q.float())
        self.register_buffer("lo", q_lower.float())
        self.register_buffer("hi", q_upper.float())
        self.register_buffer("scale", action_scale_q.float())  # per joint [rad per unit]

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = torch.clamp((obs - self.mean) * self.inv_std, -self.clip, self.clip)
        target = self.stand_q + self.scale * self.actor(x)
        return torch.minimum(torch.maximum(target, self.lo), self.hi)


def layout(joints: list[str], kp: list[float], kd: list[float], effort: list[float],
           policy_hz: float, deployment: dict[str, Any] | None = None,
           gait_period_s: float | None = None,
           observations: tuple[str, ...] | None = None,
           cadence: tuple[Any, float] | None = None) -> dict[str, Any]:
    """policy.json's layout. `cadence`: (rows, min speed [m/s]) of a clock that follows the
    command (env.gait.cadence), instead of `gait_period_s`."""
    spec = policy_spec(len(joints), gait_period_s if cadence is None else cadence[0][0][1],
                       observations)
    out: dict[str, Any] = {
        "schema": LAYOUT_SCHEMA,
        "observation": {"size": spec.size, "fields": spec.fields(), "notes": spec.notes()},
        "action": {"size": len(joints), "meaning": "absolute target joint positions [rad]",
                   "folded_into_network": "observation normaliser (mean, std, clip) and the "
                                          "clip of the targets to the joint limits"},
        "joint_order": joints, "policy_hz": policy_hz, "quaternion_order": "wxyz",
        "pd": {"kp": kp, "kd": kd, "effort_limit_nm": effort, "target_velocity": 0.0,
               "law": "tau = clip(kp (q_target - q) - kd dq, -effort, effort), zero-order hold "
                      "of q_target over the substeps"}}
    if gait_period_s is not None:  # the runner's clock: time since the episode began
        out["gait_clock"] = {"period_s": gait_period_s, "field": GAIT_CLOCK}
    if cadence is not None:  # a phase the runner advances with the command's speed
        out["gait_clock"] = {
            "cadence": [list(map(float, r)) for r in cadence[0]], "min_speed_m_s": cadence[1],
            "field": GAIT_CLOCK,
            "rule": "left foot phase p, 0 at the reset; each policy step under a command of "
                    "speed v >= min_speed_m_s: p = (p + dt / cycle(v)) mod 1, cycle linear in "
                    "v between the rows (speed [m/s], cycle [s], stance fraction) and held "
                    "beyond them; the field is (sin 2 pi p, cos 2 pi p)"}
    out |= deployment or {}
    return out
