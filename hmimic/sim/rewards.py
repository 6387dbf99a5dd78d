"""Reward terms as pure functions of explicit arrays; each returns (N,) values. `compose` is
the one place terms are weighted and summed.

`velocity_tracking` is HumanMimic's r^V:
    r^V = beta_1 exp(-|v*_xy - v_xy|^2 / (lambda_l |v*_xy|)) + beta_2 exp(-(w*_z - w_z)^2 /
          (lambda_h |w*_z|)),
with |v*| floored at `min_command` so that a zero command (standing) stays defined. The style
reward r^S = exp(D) is the trainer's (hmimic.rl); the environment leaves it as a hook.

Every function is written against the array API (hmimic.sim.xp): NumPy arrays in, NumPy out;
torch tensors (CPU or CUDA) in, tensors on the same device out.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.xp import array_namespace

Array = NDArray[np.float64]


def linear_tracking(cmd_xy: Array, vel_xy: Array, beta: float, lam: float,
                    min_command: float = 0.1) -> Array:
    """r^V's linear term: beta exp(-|v*_xy - v_xy|^2 / (lambda max(|v*_xy|, min_command)))."""
    xp = array_namespace(cmd_xy, vel_xy)
    lin_norm = xp.maximum(xp.linalg.vector_norm(cmd_xy, axis=-1), min_command)
    err_lin = xp.sum((cmd_xy - vel_xy) ** 2, axis=-1)
    return beta * xp.exp(-err_lin / (lam * lin_norm))


def yaw_tracking(cmd_yaw: Array, yaw_rate: Array, beta: float, lam: float,
                 min_command: float = 0.1) -> Array:
    """r^V's heading term: beta exp(-(w*_z - w_z)^2 / (lambda max(|w*_z|, min_command)))."""
    xp = array_namespace(cmd_yaw, yaw_rate)
    yaw_norm = xp.maximum(xp.abs(cmd_yaw), min_command)
    return beta * xp.exp(-(cmd_yaw - yaw_rate) ** 2 / (lam * yaw_norm))


def velocity_tracking(cmd_xy: Array, vel_xy: Array, cmd_yaw: Array, yaw_rate: Array,
                      beta_lin: float, beta_yaw: float, lambda_lin: float, lambda_yaw: float,
                      min_command: float = 0.1) -> tuple[Array, Array]:
    """The paper's two normalised exponential terms (linear, heading), each (N,)."""
    return (linear_tracking(cmd_xy, vel_xy, beta_lin, lambda_lin, min_command),
            yaw_tracking(cmd_yaw, yaw_rate, beta_yaw, lambda_yaw, min_command))


def low_pass(filtered: Array, x: Array, dt_s: float, tau_s: float) -> Array:
    """One step of a first-order filter with time constant tau_s (0: x itself), exact for an
    input held over the step."""
    if tau_s <= 0.0:
        return x.copy() if isinstance(x, np.ndarray) else x.clone()
    return filtered + (1.0 - float(np.exp(-dt_s / tau_s))) * (x - filtered)


def action_rate(action: Array, last_action: Array) -> Array:
    return array_namespace(action).sum((action - last_action) ** 2, axis=-1)


def action_jerk(action: Array, last_action: Array, last_last_action: Array) -> Array:
    """Second difference of the actions: |a_t - 2 a_{t-1} + a_{t-2}|^2."""
    xp = array_namespace(action)
    return xp.sum((action - 2.0 * last_action + last_last_action) ** 2, axis=-1)


def torque(tau: Array) -> Array:
    return array_namespace(tau).sum(tau**2, axis=-1)


def joint_acceleration(dq: Array, last_dq: Array, dt: float) -> Array:
    return array_namespace(dq).sum(((dq - last_dq) / dt) ** 2, axis=-1)


def feet_air_time(air_time_s: Array, touchdown: NDArray[np.bool_], target_s: float,
                  moving: NDArray[np.bool_]) -> Array:
    """Sum over feet of (air time - target) at each touchdown, under a moving command only
    (the feet-air-time term of legged locomotion recipes): swings longer than `target_s` earn,
    shorter ones (a shuffle) cost. `air_time_s` (N, feet): the swing's duration up to and
    including this step; `touchdown` (N, feet): the foot touches now after a swing."""
    xp = array_namespace(air_time_s)
    return xp.where(moving, xp.sum((air_time_s - target_s) * touchdown, axis=-1), 0.0)


def feet_slip(sole_vel_world_xy: Array, contact: NDArray[np.bool_]) -> Array:
    """Sum over the soles in contact of their horizontal speed [m/s] (the gait metric's
    stance slip, per step). `sole_vel_world_xy` (N, feet, 2); `contact` (N, feet)."""
    xp = array_namespace(sole_vel_world_xy)
    return xp.sum(xp.linalg.vector_norm(sole_vel_world_xy, axis=-1) * contact, axis=-1)


def capture(excursion_m: Array, standing: NDArray[np.bool_], max_m: float) -> Array:
    """The capture point's distance [m] outside the support of the soles in contact
    (hmimic.sim.support.excursion_m), capped at `max_m`, under a standing command only: 0
    while the robot could stop on its ankles alone; past the no-step bound of a push only a
    step (a new support under the capture point) brings it back to 0. Walking moves the
    capture point ahead of the stance sole every step, so moving commands are not scored."""
    xp = array_namespace(excursion_m)
    return xp.where(standing, xp.minimum(excursion_m, max_m), 0.0)


def gait_contact(phase: Array, contact: NDArray[np.bool_], stance_fraction: float | Array
                 ) -> Array:
    """The number of feet (0-2) whose contact agrees with the gait clock: touching in its
    stance (phase < stance_fraction), off the floor in its swing. `phase` (N, feet) in [0, 1)
    (hmimic.sim.spaces.gait_phase), `contact` (N, feet); `stance_fraction` one, or (N, 1) per
    environment (a cadence clock)."""
    xp = array_namespace(phase)
    return xp.astype(xp.sum(contact == (phase < stance_fraction), axis=-1), xp.float64)


def swing_height(sole_height_m: Array, contact: NDArray[np.bool_], target_m: float) -> Array:
    """Sum over the soles off the floor of (height above the ground - target)^2 [m^2]: a swing
    foot should clear the floor by `target_m` (a shuffle's scuffing feet cost target^2)."""
    xp = array_namespace(sole_height_m)
    return xp.sum((sole_height_m - target_m) ** 2 * ~contact, axis=-1)


def pd_torque(target: Array, q: Array, dq: Array, kp: Array, kd: Array, effort: Array) -> Array:
    """tau = kp (q* - q) - kd dq, clipped at the effort limits (target velocity 0)."""
    return array_namespace(target, q).clip(kp * (target - q) - kd * dq, -effort, effort)


def compose(terms: dict[str, Array], weights: dict[str, float]) -> Array:
    """r = sum_k w_k term_k over the weights table (each weight named once; a term without a
    weight is logged only). Summed in the table's order."""
    missing = [k for k in weights if k not in terms]
    if missing:
        raise KeyError(f"reward weights name terms that were not computed: {missing}")
    first = next(iter(terms.values()))
    out = array_namespace(first).zeros_like(first)
    for k, w in weights.items():
        out = out + w * terms[k]
    return out
