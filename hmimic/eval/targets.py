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


@dataclass(frozen=True)
class AllGaitTargets:
    """Issue 39's targets on the transitions protocol (its sweep up and down and step
    sequences), all from the physics."""

    track_m_s: float = 0.3  # |mean speed - mean command| per bin, bins 0.25 to 3.0 m/s
    track_from_m_s: float = 0.25
    track_to_m_s: float = 3.0
    hold_min_m_s: float = 3.25  # mean speed over the top hold (a 3.5 m/s top)
    run_from_m_s: float = 2.5  # run (force rule) in every up bin from here
    run_fit_band: tuple[float, float] = (2.5, 3.0)  # step freq and stride vs the run fit
    rel_run: float = 0.30
    step_survival: float = 0.95
    settle_s: float = 3.0


def _bin_lo(label: str) -> float:
    return float(label.split("-")[0])


def _num(v: Any) -> float:
    """A table value as a float; None (a JSON NaN: every environment fell) as NaN."""
    return float("nan") if v is None else float(v)


def all_gait_checks(s: dict[str, Any], t: AllGaitTargets = AllGaitTargets()) -> dict[str, Any]:
    """Pass/fail per target from a transitions summary (hmimic.stages.protocols.transitions),
    with the numbers each rests on. A target whose bins are missing (the robot fell before
    them) fails."""
    up = [r for r in s["table"] if r["phase"] == "up"]
    down = [r for r in s["table"] if r["phase"] == "down"]
    track = [r for r in up if t.track_from_m_s - 1e-9 <= _bin_lo(r["bin_m_s"]) < t.track_to_m_s]
    errs = [abs(_num(r["speed_heading_m_s"]) - _num(r["command_m_s"])) for r in track]
    want_bins = int(round((t.track_to_m_s - t.track_from_m_s) / 0.25))
    runs = [r for r in up if _bin_lo(r["bin_m_s"]) >= t.run_from_m_s - 1e-9]
    out: dict[str, Any] = {
        "sweep_no_fall": s["falls"] == 0,
        "sweep_tracking": len(errs) == want_bins and all(e <= t.track_m_s for e in errs),
        "sweep_tracking_worst_m_s": (max(errs) if errs and not any(map(math.isnan, errs))
                                     else float("nan")),  # NaN: a bin nobody reached alive
        "hold_speed": _num(s["hold"]["speed_heading_m_s"]) >= t.hold_min_m_s,
        "stands_again": s["stood_within_3s"] == len(s["stood_again"]) and s["falls"] == 0,
        "stand_at_zero": bool(up) and up[0]["gait"] == "stand",
        "run_from_2_5": bool(runs) and all(r["gait"] == "run" for r in runs),
        "down_bins_alive": bool(down) and all(r["envs_alive"] > 0 for r in down),
        "step_sequences": bool(s["steps"]) and all(r["survival"] >= t.step_survival
                                                   for r in s["steps"]),
    }
    out |= _run_fit_checks(up, s.get("run_fit"), t)
    return out


def _run_fit_checks(up: list[dict[str, Any]], fit: dict[str, Any] | None, t: AllGaitTargets
                    ) -> dict[str, Any]:
    """Running at 2.5-3.0 m/s: per-foot step frequency and stride within rel_run of the run
    clips' fit at the bin's measured speed, and a flight phase (the force rule's run)."""
    lo, hi = t.run_fit_band
    rows = [r for r in up if lo - 1e-9 <= _bin_lo(r["bin_m_s"]) < hi]
    if not fit or not rows:
        return {"running_like_the_fit": False, "running_rows": []}
    checks = []
    for r in rows:
        v = _num(r["speed_heading_m_s"])
        f_ref = fit["step_freq_hz"]["intercept"] + fit["step_freq_hz"]["slope"] * v
        s_ref = fit["stride_m"]["intercept"] + fit["stride_m"]["slope"] * v
        f_pol = 0.5 * (_num(r["step_freq_hz_l"]) + _num(r["step_freq_hz_r"]))
        stride = _num(r["stride_m"])
        checks.append({"bin_m_s": r["bin_m_s"], "freq_ratio": f_pol / f_ref,
                       "stride_ratio": stride / s_ref, "flight": _num(r["flight"]),
                       "ok": (_rel_ok(f_pol, f_ref, t.rel_run)
                              and _rel_ok(stride, s_ref, t.rel_run)
                              and r["gait"] == "run")})
    return {"running_like_the_fit": all(c["ok"] for c in checks), "running_rows": checks}
