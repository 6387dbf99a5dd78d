"""The joint actuators' law, in one place.

Two laws (`SimConfig.actuator`):

- `position`: MuJoCo's position servo, tau = kp (q* - q) - kd qdot, clipped at the effort limit
  (a constant torque box at every speed: a motor that never runs out of voltage).
- `dcmotor`: the same PD law as the on-board controller of MuJoCo's DC motor actuator
  (`<dcmotor input="pos">`, MuJoCo >= 4.1), which drives a current-controlled motor whose
  supply voltage saturates. With the nominal point (V, stall torque = effort limit, no-load
  speed = the joint's velocity limit) the delivered torque is

      tau = clip(clip(tau_pd + b qdot, -tau_e, tau_e) - b qdot, -tau_e, tau_e),  b = tau_e / w0,

  i.e. the four-quadrant torque-speed envelope of a DC motor: driving along the motion, the
  available torque falls linearly from the effort limit at rest to zero at the velocity limit
  (back-EMF eats the voltage); braking, the current limit caps it at the effort limit. Below
  the envelope it is exactly the position servo. The voltage value is arbitrary (K and R scale
  with it); V = 1.

Both keep kp, kd and the effort limit where other code reads them through this module
(`pd_gains`, `set_pd_gains`, `effort_limits`), so randomisation, export and the deploy runner
need not know the law.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
LAWS = ("position", "dcmotor")
_DC = int(mujoco.mjtGain.mjGAIN_DCMOTOR)
# MuJoCo's dcmotor gainprm layout: R, K, -, -, kp, ki, kd, Vmax
_R, _K, _KP, _KD, _VMAX = 0, 1, 4, 6, 7
VOLTAGE = 1.0


def add_actuator(spec: mujoco.MjSpec, j: mujoco.MjsJoint, kp: float, kd: float,
                 law: str = "position", velocity_rad_s: float | None = None) -> None:
    """An actuator on hinge `j` by `law`; target within the joint range, force within its
    actfrcrange (the effort limit). `dcmotor` needs the joint's no-load speed."""
    effort = float(j.actfrcrange[1])
    if law not in LAWS:
        raise ValueError(f"sim.actuator: unknown law {law!r} (available: {', '.join(LAWS)})")
    if law == "dcmotor" and not (velocity_rad_s is not None and velocity_rad_s > 0):
        raise ValueError(f"joint {j.name!r}: the dcmotor law needs a velocity limit")
    if law == "dcmotor" and not effort > 0:
        raise ValueError(f"joint {j.name!r}: the dcmotor law needs an effort limit")
    act = spec.add_actuator()
    act.name, act.target = j.name, j.name
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    if law == "position":
        act.set_to_position(kp=kp, kv=kd)
    else:
        act.set_to_dcmotor(motorconst=[0.0, 0.0], resistance=0.0,
                           nominal=[VOLTAGE, effort, float(velocity_rad_s or 0.0)],
                           saturation=[effort, 0.0, 0.0],
                           controller=[kp, 0.0, kd, 0.0, 0.0, VOLTAGE],
                           ctrlspec=int(mujoco.mjtCtrlInput.mjINPUT_POS))
    act.ctrlrange, act.ctrllimited = list(j.range), True
    act.forcerange, act.forcelimited = list(j.actfrcrange), True


def is_dcmotor(model: mujoco.MjModel) -> NDArray[np.bool_]:
    return np.asarray(model.actuator_gaintype == _DC)


def pd_gains(model: mujoco.MjModel) -> tuple[Array, Array]:
    """(kp, kd) per actuator, whichever the law."""
    dc = is_dcmotor(model)
    g, b = model.actuator_gainprm, model.actuator_biasprm
    kp = np.where(dc, g[:, _KP], g[:, 0])
    kd = np.where(dc, g[:, _KD], -b[:, 2])
    return kp, kd


def set_pd_gains(model: mujoco.MjModel, kp: Array, kd: Array) -> None:
    """Write kp, kd into every actuator (in place), whichever the law."""
    dc = is_dcmotor(model)
    g, b = model.actuator_gainprm, model.actuator_biasprm
    g[dc, _KP], g[dc, _KD] = kp[dc], kd[dc]
    pos = ~dc
    g[pos, 0] = kp[pos]
    b[pos, 1], b[pos, 2] = -kp[pos], -kd[pos]


def effort_limits(model: mujoco.MjModel) -> Array:
    return np.asarray(model.actuator_forcerange[:, 1]).copy()


def no_load_speed(model: mujoco.MjModel) -> Array:
    """The speed [rad/s] at which the driving torque reaches zero (inf for `position`)."""
    dc = is_dcmotor(model)
    g = model.actuator_gainprm
    k = np.where(dc, g[:, _K], 1.0)
    return np.where(dc, g[:, _VMAX] / np.where(k > 0, k, 1.0), np.inf)


def torque_envelope(model: mujoco.MjModel, qvel: Array) -> tuple[Array, Array]:
    """(low, high) torque each actuator can deliver at joint speeds `qvel` (..., nu)."""
    eff = effort_limits(model)
    w0 = no_load_speed(model)
    b = np.where(np.isfinite(w0), eff / np.where(np.isfinite(w0), w0, 1.0), 0.0)
    return np.clip(-eff - b * qvel, -eff, eff), np.clip(eff - b * qvel, -eff, eff)


def delivered_torque(model: mujoco.MjModel, q_target: Array, q: Array, qvel: Array) -> Array:
    """The torque the actuators apply for targets `q_target` at state (q, qvel): the PD law
    clipped to the law's envelope (numpy twin of MuJoCo's actuator force, for the regularisers
    and for checks)."""
    kp, kd = pd_gains(model)
    lo, hi = torque_envelope(model, qvel)
    return np.clip(kp * (q_target - q) - kd * qvel, lo, hi)


def saturation(model: mujoco.MjModel, tau: Array, qvel: Array, tol: float = 0.01
               ) -> NDArray[np.bool_]:
    """Where a delivered torque sits on its envelope (within `tol` of the effort limit)."""
    lo, hi = torque_envelope(model, qvel)
    eff = effort_limits(model)
    return (tau >= hi - tol * eff) | (tau <= lo + tol * eff)
