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


def posture_metrics(q: Array, names: list[str] | tuple[str, ...], q_lo: Array, q_hi: Array
                    ) -> dict[str, float]:
    """Per group: range (max - min, mean over its joints) and swing amplitude ((p95 - p5) / 2,
    mean and max over its joints) [rad]; time near a limit (worst joint, and per group)."""
    near = near_limit_fraction(q, q_lo, q_hi)
    out: dict[str, float] = {"near_limit_max": float(near.max()),
                             "joints_near_limit_over_20pct": float((near > 0.2).sum())}
    amp = (np.percentile(q, 95, axis=0) - np.percentile(q, 5, axis=0)) / 2
    rng = q.max(axis=0) - q.min(axis=0)
    for g, idx in joint_groups(names).items():
        out[f"range_rad_{g}"] = float(rng[idx].mean())
        out[f"amplitude_rad_{g}"] = float(amp[idx].mean())
        out[f"amplitude_max_rad_{g}"] = float(amp[idx].max())
        out[f"near_limit_{g}"] = float(near[idx].max())
    return out


def joints_near_limit(q: Array, names: list[str] | tuple[str, ...], q_lo: Array, q_hi: Array,
                      over: float = 0.2) -> dict[str, float]:
    """The joints that sit within NEAR_LIMIT_RAD of a limit more than `over` of the time."""
    near = near_limit_fraction(q, q_lo, q_hi)
    return {names[i]: float(near[i]) for i in np.flatnonzero(near > over)}
