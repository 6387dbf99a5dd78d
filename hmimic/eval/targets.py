"""The walking targets of the imitation issue, checked on one gait-vs-reference row.

A row is what `gait_vs_reference` writes per clip: each metric twice, `<key>_ref` (the retargeted
clip, kinematic) and `<key>_policy` (the simulated policy at the clip's measured speed). All
values are from the physics; this module only compares them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class WalkTargets:
    rel_step_freq: float = 0.30     # per foot, |policy / ref - 1| <=
    rel_stride: float = 0.30
    min_clearance_m: float = 0.05   # swing-foot peak height
    max_slip_m_s: float = 0.05      # stance-foot slip (the policy's contact-point slip)
    duty_abs: float = 0.15          # |policy - ref| <=
    max_heading_drift_deg_s: float = 0.5


def _get(row: dict[str, Any], key: str) -> float:
    v = row.get(key, float("nan"))
    return float(v) if v is not None else float("nan")


def _rel_ok(p: float, r: float, tol: float) -> bool:
    return math.isfinite(p) and math.isfinite(r) and r > 0 and abs(p / r - 1.0) <= tol


def walk_target_checks(row: dict[str, Any], t: WalkTargets = WalkTargets()) -> dict[str, bool]:
    """Pass/fail per target. A metric that could not be measured (nan: no steps, every
    environment fell) fails. Joint limits: the policy may not have more joints near a limit
    for > 20 % of the window than the reference has (a count, not a per-joint match)."""
    p = {k: _get(row, f"{k}_policy") for k in
         ("step_freq_hz", "stride_m", "clearance_m", "slip_m_s", "duty", "yaw_rate_deg_s",
          "joints_near_limit_over_20pct")}
    r = {k: _get(row, f"{k}_ref") for k in
         ("step_freq_hz", "stride_m", "duty", "joints_near_limit_over_20pct")}
    # the policy's slip is its feet's speed at their contacts in force stance (issue 39's rule:
    # a heel or toe roll is not a slip); a row without it (older reports) keeps the sole's
    slip = _get(row, "contact_slip_m_s_policy")
    p["slip_m_s"] = slip if math.isfinite(slip) else p["slip_m_s"]
    ref_limits = r["joints_near_limit_over_20pct"]
    ref_limits = ref_limits if math.isfinite(ref_limits) else 0.0
    return {
        "step_freq": _rel_ok(p["step_freq_hz"], r["step_freq_hz"], t.rel_step_freq),
        "stride": _rel_ok(p["stride_m"], r["stride_m"], t.rel_stride),
        "clearance": math.isfinite(p["clearance_m"]) and p["clearance_m"] >= t.min_clearance_m,
        "slip": math.isfinite(p["slip_m_s"]) and p["slip_m_s"] <= t.max_slip_m_s,
        "duty": (math.isfinite(p["duty"]) and math.isfinite(r["duty"])
                 and abs(p["duty"] - r["duty"]) <= t.duty_abs),
        "heading": (math.isfinite(p["yaw_rate_deg_s"])
                    and abs(p["yaw_rate_deg_s"]) <= t.max_heading_drift_deg_s),
        "joint_limits": (math.isfinite(p["joints_near_limit_over_20pct"])
                         and p["joints_near_limit_over_20pct"]
                         <= ref_limits),
    }
