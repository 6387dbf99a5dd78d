"""Episode terminations: pure functions of the simulated state (falls, unstable physics), and
the fall conditions by name (`TERMINATIONS`), listed in `env.terminations` and run in one loop;
an episode ends when any listed one holds (or at its time-out). Each is counted by name in the
step's info and logged per iteration as `termination/<name>` (the share of environments a
step). Written against the array API (hmimic.sim.xp): NumPy arrays or torch tensors."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.xp import array_namespace

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]


def fallen(base_height_m: Array, min_height_m: float, non_foot_contacts: Array) -> Mask:
    """Base below min_height_m (above the ground under it), or any body but the soles touching
    the terrain."""
    return (base_height_m < min_height_m) | (non_foot_contacts > 0)


def unstable(state: Array, qvel: Array, time_before_s: Array, dt_s: float,
             max_joint_vel_rad_s: float) -> Mask:
    """NaN / infinite states, huge velocities, or a simulation MuJoCo reset itself (its time
    restarted at 0)."""
    xp = array_namespace(state, qvel)
    return (~xp.all(xp.isfinite(state), axis=1)
            | (xp.max(xp.abs(qvel), axis=1) > max_joint_vel_rad_s)
            | (state[:, 0] < time_before_s + 0.5 * dt_s))


#: (base height above the ground [m], the fall height [m], contacts of bodies but the soles
#: with the terrain) -> (N,) whether the condition holds
Condition = Callable[[Array, float, Array], Mask]
TERMINATIONS: dict[str, Condition] = {
    "base_height": lambda height_m, min_height_m, others: height_m < min_height_m,
    "body_contact": lambda height_m, min_height_m, others: others > 0,
}
DEFAULT_TERMINATIONS = ("base_height", "body_contact")  # `fallen`


def terminations(names: tuple[str, ...], height_m: Array, min_height_m: float,
                 others: Array) -> dict[str, Mask]:
    """Each listed condition of this step, by name."""
    return {n: TERMINATIONS[n](height_m, min_height_m, others) for n in names}


def any_of(conditions: dict[str, Mask], n: int) -> Mask:
    masks = list(conditions.values())
    if not masks:
        return np.zeros(n, dtype=bool)
    out = array_namespace(masks[0]).zeros_like(masks[0])  # a new mask, as the conditions' type
    for m in masks:
        out = out | m
    return out
