"""How a policy's action maps to joint targets: target_q = offset_q + scale_q * a.

`action_offset` picks the pose a = 0 stands for; `action_scale_by` picks the per-joint scale:
- ``uniform``: scale_q = action_scale [rad] on every joint (the JAXON runs so far);
- ``effort``: scale_q = action_scale * effort_limit / kp [rad], so a = 1 asks each joint's
  PD loop for the same fraction of its torque limit at rest (mjlab's G1 recipe with 0.25). A
  weak joint (G1's 5 N m wrists, kp 17) then moves 0.07 rad per unit, a hip 0.55 rad.
Both vectors travel in the checkpoint and the export, so a run always maps actions as trained.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def action_scale_q(mode: str, action_scale: float, kp: Array, effort_limit: Array) -> Array:
    """The per-joint action scale [rad per unit action] of `mode` (uniform | effort)."""
    kp, effort_limit = np.asarray(kp, dtype=float), np.asarray(effort_limit, dtype=float)
    if mode == "uniform":
        return np.full(kp.shape, float(action_scale))
    if mode == "effort":
        if np.any(kp <= 0) or np.any(effort_limit <= 0):
            raise ValueError("action_scale_by=effort needs every actuator's kp and effort "
                             "limit > 0")
        return float(action_scale) * effort_limit / kp
    raise ValueError(f"action_scale_by: unknown {mode!r}; valid: uniform, effort")


def saved_scale_q(state: dict[str, Any], action_scale: float, n: int) -> Array:
    """The per-joint scale a checkpoint's policy was trained with; checkpoints from before
    per-joint scales hold none and were uniform at their config's `action_scale`."""
    if "action_scale_q" in state:
        return np.asarray(state["action_scale_q"], dtype=float)
    return np.full(n, float(action_scale))
