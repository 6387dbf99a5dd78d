"""Joint-space posture metrics: range and swing amplitude per joint group, time near limits."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: How close to a joint limit counts as "on the stop" [rad].
NEAR_LIMIT_RAD = 0.02


def joint_groups(names: list[str] | tuple[str, ...]) -> dict[str, list[int]]:
    """Group joints by the name part before the first '_' (JAXON: CHEST, LARM, RARM, LLEG,
    RLEG); a robot with other names still gets one group per prefix."""
    groups: dict[str, list[int]] = {}
    for i, n in enumerate(names):
        groups.setdefault(n.split("_")[0], []).append(i)
    return groups


def near_limit_fraction(q: Array, q_lo: Array, q_hi: Array,
                        tol_rad: float = NEAR_LIMIT_RAD) -> Array:
    """Per joint, the fraction of frames within tol of either limit, (n,)."""
    near = (q - q_lo < tol_rad) | (q_hi - q < tol_rad)
    return near.mean(axis=0)


def swing_amplitude(q: Array) -> Array:
    """Per joint, half the 5-95 percentile range [rad] (robust to a stray frame)."""
    return (np.percentile(q, 95, axis=0) - np.percentile(q, 5, axis=0)) / 2


def posture_metrics(q: Array, names: list[str] | tuple[str, ...], q_lo: Array, q_hi: Array
                    ) -> dict[str, float]:
    """Per group: range (max - min, mean over its joints) and swing amplitude ((p95 - p5) / 2,
    mean and max over its joints) [rad]; time near a limit (worst joint, and per group)."""
    near = near_limit_fraction(q, q_lo, q_hi)
    out: dict[str, float] = {"near_limit_max": float(near.max()),
                             "joints_near_limit_over_20pct": float((near > 0.2).sum())}
    amp = swing_amplitude(q)
    rng = q.max(axis=0) - q.min(axis=0)
    for g, idx in joint_groups(names).items():
        out[f"range_rad_{g}"] = float(rng[idx].mean())
        out[f"amplitude_rad_{g}"] = float(amp[idx].mean())
        out[f"amplitude_max_rad_{g}"] = float(amp[idx].max())
        out[f"near_limit_{g}"] = float(near[idx].max())
    return out


def joint_gaps(q_policy: Array, q_ref: Array, names: list[str] | tuple[str, ...],
               std_floor_rad: float = 0.05, top: int | None = None) -> list[dict[str, float | str]]:
    """Per joint, how far the policy's posture sits from the reference's, largest first.

    `z` is the mean difference in units of the reference's spread (its std, at least
    std_floor_rad so that a joint the reference holds still does not blow up); amplitudes as
    in posture_metrics. A defect in one clip's retargeting or a joint the policy never uses
    shows up here as one large |z|."""
    mp, mr = q_policy.mean(axis=0), q_ref.mean(axis=0)
    z = (mp - mr) / np.maximum(q_ref.std(axis=0), std_floor_rad)
    ap, ar = swing_amplitude(q_policy), swing_amplitude(q_ref)
    order = np.argsort(-np.abs(z))[:top]
    return [{"joint": names[i], "mean_rad_policy": float(mp[i]), "mean_rad_ref": float(mr[i]),
             "amplitude_rad_policy": float(ap[i]), "amplitude_rad_ref": float(ar[i]),
             "z": float(z[i])} for i in order]
