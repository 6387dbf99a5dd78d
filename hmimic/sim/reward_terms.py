"""The reward's named terms: one registry, in summation order, that the env runs in one loop.

Each term is a function `f(env, sig) -> (N,)` of the env (its config, commands and state) and
the step's signals (`Signals`: what the physics measured this step, computed once by the env
before the loop); the maths lives in the pure functions of `hmimic.sim.rewards`. Each term's
weight is a field of `RewardConfig` (`weight=` names it where it differs from the term's name;
`velocity` weights both r^V terms, the paper's mu_1), its parameters the fields it reads.

Adding a reward is one function here and one config line:

    @reward_term("base_height")                  # hmimic/sim/reward_terms.py
    def base_height(env, sig):
        return (env.base_height() - 1.0) ** 2

    env: {rewards: {base_height: -0.5}}          # the config (--set env.rewards.base_height=-0.5)

A weight that names no registered term is refused by the config (the error lists the terms);
a registered term without a weight is computed and logged only. `style` is the motion critic's
r^S = exp(D): the trainer computes it (hmimic.rl), the registry only places it in the sum.

Terms are written against the array API (hmimic.sim.xp), as the maths they call: the env's
arrays may be NumPy's or torch tensors of its device.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hmimic.sim import rewards as R
from hmimic.sim.gait import stance_targets
from hmimic.sim.spaces import foot_phases, gait_phase
from hmimic.sim.terrain import terrain_height
from hmimic.sim.xp import array_namespace, zeros

if TYPE_CHECKING:
    from hmimic.sim.env import VecEnv

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Signals:
    """One step's measurements that several terms share (computed once, before the loop)."""

    bad: NDArray[np.bool_]  # (N,) unstable states (reset; their sensors may be non-finite)
    fell: NDArray[np.bool_]  # (N,) fallen this step: any of fell_by
    fell_by: dict[str, NDArray[np.bool_]]  # (N,) per listed termination (env.terminations)
    contact: NDArray[np.bool_]  # (N, 2) left, right sole touching the floor
    soles_world: Array  # (N, 2, 3) sole positions [m]
    sole_vel_world_xy: Array  # (N, 2, 2) sole speeds over the step [m/s]
    lin_vel_local: Array  # (N, 3) base linear velocity in the base frame [m/s]
    yaw_rate: Array  # (N,) the base yaw rate r^V tracks (filtered) [rad/s]
    tau: Array  # (N, nu) actuator torques [N m]
    air_time_s: Array  # (N, 2) each sole's swing so far, this step included [s]
    touchdown: NDArray[np.bool_]  # (N, 2) the sole lands now after a swing


Term = Callable[["VecEnv", Signals], Array]


@dataclass(frozen=True)
class RewardTerm:
    name: str
    weight: str  # the RewardConfig field that weights it
    func: Term | None  # None: computed by the trainer (style)


#: name -> term, in summation order.
REWARD_TERMS: dict[str, RewardTerm] = {}


def reward_term(name: str, weight: str | None = None) -> Callable[[Term], Term]:
    """Register `f(env, sig)` as the reward term `name`, weighted by config field `weight`."""
    def register(func: Term) -> Term:
        if name in REWARD_TERMS:
            raise ValueError(f"reward term {name!r} is registered twice")
        REWARD_TERMS[name] = RewardTerm(name, weight or name, func)
        return func
    return register


@reward_term("vel_lin", weight="velocity")
def vel_lin(env: VecEnv, sig: Signals) -> Array:
    """r^V's linear term (the paper's normalised exponential)."""
    w = env.cfg.rewards
    return R.linear_tracking(env.command[:, :2], sig.lin_vel_local[:, :2], w.beta_lin,
                             w.lambda_lin, w.min_command)


@reward_term("vel_yaw", weight="velocity")
def vel_yaw(env: VecEnv, sig: Signals) -> Array:
    """r^V's heading term, on the filtered yaw rate (rewards.yaw_rate_filter_s)."""
    w = env.cfg.rewards
    return R.yaw_tracking(env.command[:, 2], sig.yaw_rate, w.beta_yaw, w.lambda_yaw,
                          w.min_command)


REWARD_TERMS["style"] = RewardTerm("style", "style", None)


@reward_term("action_rate")
def action_rate(env: VecEnv, sig: Signals) -> Array:
    return R.action_rate(env.action, env.last_action)


@reward_term("action_jerk")
def action_jerk(env: VecEnv, sig: Signals) -> Array:
    return R.action_jerk(env.action, env.last_action, env.last_last_action)


@reward_term("torque")
def torque(env: VecEnv, sig: Signals) -> Array:
    return R.torque(sig.tau)


@reward_term("joint_acc", weight="joint_acceleration")
def joint_acc(env: VecEnv, sig: Signals) -> Array:
    return R.joint_acceleration(env.qvel[:, 6:], env.last_dq, env.dt)


@reward_term("termination")
def termination(env: VecEnv, sig: Signals) -> Array:
    xp = array_namespace(sig.fell)
    return xp.astype(sig.fell, xp.float64)


@reward_term("feet_air_time")
def feet_air_time(env: VecEnv, sig: Signals) -> Array:
    """Air time - target at each touchdown, under moving commands
    (rewards.feet_air_time_target_s)."""
    w = env.cfg.rewards
    xp = array_namespace(env.command)
    moving = xp.linalg.vector_norm(env.command[:, :2], axis=1) > w.min_command
    return R.feet_air_time(sig.air_time_s, sig.touchdown, w.feet_air_time_target_s, moving)


@reward_term("feet_slip")
def feet_slip(env: VecEnv, sig: Signals) -> Array:
    # an unstable state's sensors may be non-finite: its slip is 0, not NaN * 0
    xp = array_namespace(sig.sole_vel_world_xy)
    return xp.where(sig.bad, 0.0, R.feet_slip(sig.sole_vel_world_xy, sig.contact))


@reward_term("capture")
def capture(env: VecEnv, sig: Signals) -> Array:
    """Under standing commands (linear and yaw below min_command); computed only when weighted
    (1-2 ms a step for 128 environments), else 0."""
    w = env.cfg.rewards
    if not w.capture:
        return zeros(env.n, like=env.command)
    xp = array_namespace(env.command)
    standing = (xp.linalg.vector_norm(env.command[:, :2], axis=1) < w.min_command) \
        & (xp.abs(env.command[:, 2]) < w.min_command)
    return xp.where(sig.bad, 0.0, R.capture(env.capture_excursion(sig.contact), standing,
                                            w.capture_max_m))


@reward_term("gait_contact")
def gait_contact(env: VecEnv, sig: Signals) -> Array:
    """The feet agreeing with the gait clock at the time after this step (the one the next
    observation shows); 0 without a clock."""
    g = env.cfg.gait
    if g.cadence is not None:  # the clock follows the command (hmimic.sim.gait; NumPy)
        speed = np.linalg.norm(env.command[:, :2], axis=1)
        return R.gait_contact(foot_phases(env.gait_phase), sig.contact,
                              stance_targets(g.cadence, speed, env.cfg.rewards.min_command))
    if g.clock_period_s is None:
        return zeros(env.n, like=env.command)
    xp = array_namespace(env.command)
    phase = gait_phase(xp.astype(env.steps, xp.float64) * env.dt, g.clock_period_s)
    return R.gait_contact(phase, sig.contact, g.stance_fraction)


@reward_term("swing_height")
def swing_height(env: VecEnv, sig: Signals) -> Array:
    """The swing soles' height above the ground against gait.swing_height_m; 0 without a clock."""
    g = env.cfg.gait
    if not g.clocked:
        return zeros(env.n, like=env.command)
    height = sig.soles_world[:, :, 2] - terrain_height(env.terrain_boxes,
                                                       sig.soles_world[:, :, :2])
    xp = array_namespace(sig.soles_world)
    return R.swing_height(xp.where(sig.bad[:, None], g.swing_height_m, height), sig.contact,
                          g.swing_height_m)


def compute_terms(env: VecEnv, sig: Signals) -> dict[str, Array]:
    """Every registered env term of this step (style is the trainer's), by name."""
    return {t.name: t.func(env, sig) for t in REWARD_TERMS.values() if t.func is not None}


def reward_weights(cfg: Any, with_style: bool) -> dict[str, float]:
    """Term name -> weight from a RewardConfig, in summation order (style only where a critic
    gives it); terms without a weight are left out (logged only)."""
    out = {}
    for t in REWARD_TERMS.values():
        if t.func is None and not with_style:
            continue
        w = getattr(cfg, t.weight, None)
        if w is None:
            w = (cfg.model_extra or {}).get(t.weight)
        if w is not None:
            out[t.name] = float(w)
    return out


def weight_names() -> set[str]:
    """The RewardConfig keys that weight a term."""
    return {t.weight for t in REWARD_TERMS.values()}
