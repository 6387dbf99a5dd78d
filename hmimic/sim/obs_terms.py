"""The policy observation's and the style feature's named terms: two registries, each term a
small function of one state, listed by name in the env config (`env.observations`,
`env.style_features`) and laid out in that order by one loop (`ObservationSpec.compose`).

Policy-observation terms read a `PolicyState` (what the robot measures, built by the env, by
the standalone deploy runner and by tests from the same arrays); style terms read a
`KinematicState`, which the env builds from its sensors and hmimic.sim.reference from a
retargeted clip, so that the motion critic compares like with like. Each term states its size
for n joints and, for the actor's symmetry loss, how it reflects left-right (`mirror`: a sign
per component for a base vector, "joints" for a term laid out per joint).

Adding an observation is one function here and one config line:

    @observation_term("base_height_m", size=lambda n: 1, mirror=(1.0,))
    def base_height(s: PolicyState) -> Array:        # PolicyState grows the field it needs
        ...

    env: {observations: [base_ang_vel_base_rad_s, ..., base_height_m]}

HumanMimic's layouts (Sec. IV-A), the defaults: the observation (9 + 3 n; 102 for JAXON's 31
joints) base angular velocity, velocity command, projected gravity, joint positions, joint
velocities, last actions, and with a gait clock (sim.env_config.GaitConfig) its sin and cos
last; the style feature (16 + 2 n; 78) base height, base linear and angular velocity, projected
gravity, joint positions and velocities, both feet relative to the base.

The terms and the loop are written against the array API (hmimic.sim.xp): a state of NumPy
arrays gives a NumPy observation, one of torch tensors a tensor on their device.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hmimic.sim.spaces import (
    GAIT_CLOCK,
    Array,
    ObservationSpec,
    Term,
    gait_clock,
    phase_clock,
)
from hmimic.sim.xp import is_tensor


@dataclass(frozen=True)
class PolicyState:
    """What the policy's observation terms read, for N environments (base frame = the floating
    base's; quaternions (w, x, y, z), hmimic.skeleton.rotations)."""

    base_ang_vel_base_rad_s: Array  # (N, 3)
    command: Array  # (N, 3) vx, vy [m/s], yaw rate [rad/s]
    gravity_base: Array  # (N, 3) unit gravity in the base frame
    q_rad: Array  # (N, n)
    dq_rad_s: Array  # (N, n)
    last_action_rad: Array  # (N, n) the previous step's clipped joint targets
    time_s: Array | None = None  # (N,) since the episode began (the gait clock)
    gait_period_s: float | None = None
    gait_phase: Array | None = None  # (N,) the left foot's phase of a cadence clock (gait.py)


@dataclass(frozen=True)
class KinematicState:
    """What the style terms read, from the simulator or from a reference clip (N states)."""

    height_m: Array  # (N,) base height
    lin_vel_base_m_s: Array  # (N, 3)
    ang_vel_base_rad_s: Array  # (N, 3)
    gravity_base: Array  # (N, 3)
    q_rad: Array  # (N, n)
    dq_rad_s: Array  # (N, n)
    feet_pos_base_m: Array  # (N, 6) left then right sole, relative to the base, base frame


Mirror = tuple[float, ...] | str | None


@dataclass(frozen=True)
class NamedTerm:
    name: str
    size: Callable[[int], int]  # entries for n joints
    func: Callable
    mirror: Mirror = None
    note: str = ""

    def spec_term(self, num_joints: int) -> Term:
        return Term(self.name, self.size(num_joints), note=self.note, mirror=self.mirror)


#: name -> term; the config lists which enter and in what order.
OBSERVATION_TERMS: dict[str, NamedTerm] = {}
STYLE_TERMS: dict[str, NamedTerm] = {}


def _registrar(table: dict[str, NamedTerm], kind: str):
    def decorator(name: str, size: Callable[[int], int], mirror: Mirror = None,
                  note: str = "") -> Callable[[Callable], Callable]:
        def register(func: Callable) -> Callable:
            if name in table:
                raise ValueError(f"{kind} term {name!r} is registered twice")
            table[name] = NamedTerm(name, size, func, mirror, note)
            return func
        return register
    return decorator


observation_term = _registrar(OBSERVATION_TERMS, "observation")
style_term = _registrar(STYLE_TERMS, "style")


def _three(n: int) -> int:
    return 3


def _per_joint(n: int) -> int:
    return n


# --------------------------------------------------------------- the policy observation
@observation_term("base_ang_vel_base_rad_s", _three, mirror=(-1.0, 1.0, -1.0),
                  note="gyro: base angular velocity in the base frame (MuJoCo free-joint "
                       "qvel[3:6])")  # a pseudo-vector: (-wx, wy, -wz) in the mirror
def _base_ang_vel(s: PolicyState) -> Array:
    return s.base_ang_vel_base_rad_s


@observation_term("command_vx_vy_m_s_yaw_rad_s", _three, mirror=(1.0, -1.0, -1.0))
def _command(s: PolicyState) -> Array:
    return s.command


@observation_term("projected_gravity_base", _three, mirror=(1.0, -1.0, 1.0),
                  note="unit gravity (0, 0, -1) in the base frame")
def _gravity(s: PolicyState) -> Array:
    return s.gravity_base


@observation_term("joint_pos_rad", _per_joint, mirror="joints",
                  note="absolute joint positions (not offsets)")
def _joint_pos(s: PolicyState) -> Array:
    return s.q_rad


@observation_term("joint_vel_rad_s", _per_joint, mirror="joints")
def _joint_vel(s: PolicyState) -> Array:
    return s.dq_rad_s


@observation_term("last_action_rad", _per_joint, mirror="joints",
                  note="the previous policy step's target joint positions after clipping to "
                       "the joint limits; at reset the initial joint positions")
def _last_action(s: PolicyState) -> Array:
    return s.last_action_rad


# the mirror swaps the feet, whose phases are half a period apart: (sin, cos) negate
@observation_term(GAIT_CLOCK, lambda n: 2, mirror=(-1.0, -1.0),
                  note="sin, cos of 2 pi t / period, t the time since the episode began: the "
                       "left foot's gait phase (the right foot's is half a period on)")
def _gait_clock(s: PolicyState) -> Array:
    if s.gait_phase is not None:  # a clock that follows the command (env.gait.cadence)
        return phase_clock(s.gait_phase)
    if s.time_s is None or s.gait_period_s is None:
        raise ValueError(f"observation term {GAIT_CLOCK}: needs env.gait.clock_period_s")
    return gait_clock(s.time_s, s.gait_period_s)


DEFAULT_OBSERVATIONS: tuple[str, ...] = (
    "base_ang_vel_base_rad_s", "command_vx_vy_m_s_yaw_rad_s", "projected_gravity_base",
    "joint_pos_rad", "joint_vel_rad_s", "last_action_rad")


# --------------------------------------------------------------- the style feature
@style_term("height", lambda n: 1)
def _height(s: KinematicState) -> Array:
    return s.height_m.reshape(-1, 1)


@style_term("base_lin_vel", _three)
def _lin_vel(s: KinematicState) -> Array:
    return s.lin_vel_base_m_s


@style_term("base_ang_vel", _three)
def _ang_vel(s: KinematicState) -> Array:
    return s.ang_vel_base_rad_s


@style_term("gravity", _three)
def _style_gravity(s: KinematicState) -> Array:
    return s.gravity_base


@style_term("joint_pos", _per_joint)
def _style_joint_pos(s: KinematicState) -> Array:
    return s.q_rad


@style_term("joint_vel", _per_joint)
def _style_joint_vel(s: KinematicState) -> Array:
    return s.dq_rad_s


@style_term("feet", lambda n: 6)
def _feet(s: KinematicState) -> Array:
    return s.feet_pos_base_m


DEFAULT_STYLE_FEATURES: tuple[str, ...] = (
    "height", "base_lin_vel", "base_ang_vel", "gravity", "joint_pos", "joint_vel", "feet")


# --------------------------------------------------------------- layouts and the loop
def observation_names(names: tuple[str, ...] | None, gait_period_s: float | None
                      ) -> tuple[str, ...]:
    """The listed observation terms (None: the paper's), the gait clock appended where a
    period is set and the list leaves it out (the paper's layout stays a prefix)."""
    out = tuple(DEFAULT_OBSERVATIONS if names is None else names)
    if gait_period_s is not None and GAIT_CLOCK not in out:
        out += (GAIT_CLOCK,)
    return out


def policy_spec(num_joints: int, gait_period_s: float | None = None,
                names: tuple[str, ...] | None = None) -> ObservationSpec:
    """The actor/critic observation's layout: the listed terms in order."""
    return ObservationSpec(tuple(OBSERVATION_TERMS[k].spec_term(num_joints)
                                 for k in observation_names(names, gait_period_s)))


def style_spec(num_joints: int, names: tuple[str, ...] | None = None) -> ObservationSpec:
    """The motion critic's per-frame style feature's layout."""
    return ObservationSpec(tuple(STYLE_TERMS[k].spec_term(num_joints)
                                 for k in (DEFAULT_STYLE_FEATURES if names is None else names)))


def observe_terms(spec: ObservationSpec, state: PolicyState) -> Array:
    """(N, spec size): each listed observation term of `state`, in order."""
    return spec.compose({t.name: OBSERVATION_TERMS[t.name].func(state) for t in spec.terms})


def style_terms(spec: ObservationSpec, state: KinematicState) -> Array:
    """(N, spec size): each listed style term of `state`, in order."""
    return spec.compose({t.name: STYLE_TERMS[t.name].func(state) for t in spec.terms})


def policy_observation(base_ang_vel_base: Array, command: Array, proj_gravity: Array,
                       q: Array, dq: Array, last_action: Array,
                       clock: tuple[Array, float] | None = None) -> Array:
    """(N, 9 + 3 n) the paper's observation from arrays; `clock` (time since the episode
    began [s] (N,), gait period [s]) appends the gait clock."""
    t, period = (None, None) if clock is None else clock
    state = PolicyState(base_ang_vel_base, command, proj_gravity, q, dq, last_action, t, period)
    return observe_terms(policy_spec(q.shape[-1], period), state)


def style_features(base_height_m: Array, base_lin_vel_base: Array, base_ang_vel_base: Array,
                   proj_gravity: Array, q: Array, dq: Array, feet_pos_base: Array,
                   names: tuple[str, ...] | None = None) -> Array:
    """(N, 16 + 2 n) the style feature from arrays; feet_pos_base is (N, 2, 3) or (N, 6)."""
    if not is_tensor(q):
        feet_pos_base, base_height_m = np.asarray(feet_pos_base), np.asarray(base_height_m)
    feet = feet_pos_base.reshape(feet_pos_base.shape[0], -1)
    state = KinematicState(base_height_m, base_lin_vel_base, base_ang_vel_base,
                           proj_gravity, q, dq, feet)
    return style_terms(style_spec(q.shape[-1], names), state)
