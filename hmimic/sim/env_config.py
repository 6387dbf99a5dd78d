"""Typed configuration of the vectorised environment."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from hmimic.errors import check_known
from hmimic.sim.commands import COMMAND_TERMS
from hmimic.sim.config import SimConfig
from hmimic.sim.events import DEFAULT_EVENTS, EVENT_TERMS
from hmimic.sim.obs_terms import (
    DEFAULT_OBSERVATIONS,
    DEFAULT_STYLE_FEATURES,
    OBSERVATION_TERMS,
    STYLE_TERMS,
)
from hmimic.sim.reward_terms import weight_names
from hmimic.sim.spaces import GAIT_CLOCK
from hmimic.sim.terminations import DEFAULT_TERMINATIONS, TERMINATIONS


class CommandConfig(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    lin_vel_x: tuple[float, float] = (0.0, 5.0)  # [m/s]
    lin_vel_y: tuple[float, float] = (0.0, 0.0)
    yaw_rate: tuple[float, float] = (-1.0, 1.0)  # [rad/s]
    resample_s: float = Field(10.0, gt=0, description="new command every ... seconds")
    max_lin_vel_x: float = Field(5.0, description="curriculum hook: upper bound in use")
    stand_prob: float = Field(0.0, ge=0, le=1, description="share of zero (stand) commands")
    mode: str = Field("uniform", description=(
        "the command term (hmimic.sim.commands.COMMAND_TERMS): uniform: vx uniform in "
        "lin_vel_x (stand_prob zeros); reference: a motion label by the reference mix, then vx "
        "in its measured speed range (stand: 0), and reference-initialised resets in a frame "
        "of that label"))
    label_speed_m_s: dict[str, tuple[float, float]] | None = Field(None, description=(
        "reference mode: the forward-speed range [m/s] commanded for each label named here, in "
        "place of its measured range (5th-95th percentile of its frames); e.g. contiguous "
        "bands so that the speeds between the walks and the runs are asked for too; None: "
        "every label's measured range"))
    ramp_prob: float = Field(0.0, ge=0, le=1, description=(
        "share of forward-speed draws approached at a limited rate instead of jumped to: "
        "from 0 after a reset in the stand pose, from the old command at a resample"))
    ramp_accel_m_s2: tuple[float, float] = Field((0.1, 1.0), description=(
        "range of the ramps' rates [m/s^2], drawn uniformly per ramp"))

    @field_validator("mode")
    @classmethod
    def _known_mode(cls, v: str) -> str:
        check_known("command mode", v, COMMAND_TERMS)
        return v

    @field_validator("label_speed_m_s")
    @classmethod
    def _ordered_ranges(cls, v: dict[str, tuple[float, float]] | None
                        ) -> dict[str, tuple[float, float]] | None:
        for label, (lo, hi) in (v or {}).items():
            if not 0.0 <= lo <= hi:
                raise ValueError(f"{label}: needs 0 <= low <= high, got {[lo, hi]}")
        return v

    @field_validator("ramp_accel_m_s2")
    @classmethod
    def _positive_range(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not 0.0 < v[0] <= v[1]:
            raise ValueError(f"needs 0 < low <= high, got {list(v)}")
        return v


class RewardConfig(BaseModel):
    """The weights of the reward's named terms (hmimic.sim.reward_terms, summed in the
    registry's order by hmimic.sim.rewards.compose): r = velocity r^V + style r^S + the
    weighted regularisers, and the terms' parameters. r^V's shape: beta, lambda, min_command
    (the paper's r^V). A term added to the registry takes its weight as an extra key here."""

    model_config = ConfigDict(frozen=True, extra="allow")
    beta_lin: float = 1.0
    beta_yaw: float = 0.5
    lambda_lin: float = 0.25
    lambda_yaw: float = 0.25
    min_command: float = 0.1
    yaw_rate_filter_s: float = Field(0.0, ge=0.0, description=(
        "time constant [s] of a first-order filter on the base yaw rate that r^V's heading "
        "term tracks; 0: the instantaneous rate. A human's pelvis turns back and forth within "
        "each stride (the walk clips: yaw rate std 0.3-0.5 rad/s), which the instantaneous "
        "term scores 0.14-0.22 at a zero yaw command (1 s: 0.60-0.77); the paper tracks the "
        "velocity over a gait cycle"))
    velocity: float = Field(0.5, description="mu_1: weight of r^V (both terms)")
    style: float = Field(0.5, description="mu_2: weight of the motion critic's r^S = exp(D)")
    action_rate: float = -0.005
    action_jerk: float = -0.0025
    torque: float = -5e-7
    joint_acceleration: float = -5e-8
    termination: float = -2.5
    feet_air_time: float = Field(0.0, description=(
        "weight of the feet-air-time regulariser (sum of air time - target at touchdowns, "
        "moving commands only); 0: off, the paper relies on the critic"))
    feet_air_time_target_s: float = Field(0.4, gt=0.0)
    feet_slip: float = Field(0.0, le=0.0, description=(
        "weight of the stance foot-slip penalty (sum of the horizontal speed [m/s] of the "
        "soles in contact, from their world positions over the step); 0: off"))
    capture: float = Field(0.0, le=0.0, description=(
        "weight of the capture-point term under standing commands: the distance [m] of the "
        "linear inverted pendulum's capture point outside the support of the soles in contact "
        "(hmimic.sim.support), capped at capture_max_m; 0 when captured, so it costs only a "
        "state that needs a step; 0: off (not computed, logged as 0)"))
    capture_max_m: float = Field(0.25, gt=0.0)
    gait_contact: float = Field(0.0, ge=0.0, description=(
        "weight of the gait-clock contact term: the feet whose sole contact agrees with the "
        "clock's stance (phase < gait.stance_fraction) or swing, 0-2 a step, at every command "
        "(so a standing command steps in place); needs gait.clock_period_s; 0: off"))
    swing_height: float = Field(0.0, le=0.0, description=(
        "weight of the swing-height term: sum over the soles off the floor of (height above "
        "the ground - gait.swing_height_m)^2 [m^2]; needs gait.clock_period_s; 0: off"))

    @model_validator(mode="after")
    def _extra_weights_name_terms(self) -> RewardConfig:
        """A weight beyond the fields above must name a registered term (one config line adds
        a term written in hmimic.sim.reward_terms) and be a number."""
        names = weight_names()
        for k, v in (self.model_extra or {}).items():
            if k not in names:
                raise ValueError(f"{k!r} names no reward term; the terms' weights: "
                                 f"{', '.join(sorted(names))}")
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError(f"{k!r}: a term's weight must be a number, got {v!r}")
        return self


class GaitConfig(BaseModel):
    """A gait clock (unitree_rl_gym's G1 recipe): the policy sees sin and cos of a phase that
    runs at one period per gait cycle from each episode's start, the feet half a period apart,
    and rewards.gait_contact / swing_height score the feet against it. Either a fixed period
    (`clock_period_s`) or a cadence that follows the command's speed (`cadence`,
    hmimic.sim.gait)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    clock_period_s: float | None = Field(None, gt=0.0, description=(
        "gait cycle [s]; None: no clock (the paper's observation)"))
    stance_fraction: float = Field(0.55, gt=0.0, lt=1.0, description=(
        "share of each foot's cycle in stance, from phase 0"))
    swing_height_m: float = Field(0.08, gt=0.0, description="the swing-height term's target")
    cadence: tuple[tuple[float, float, float], ...] | None = Field(None, description=(
        "a clock that follows the command: rows (speed [m/s], gait cycle [s], stance "
        "fraction), linear in the speed between rows and held beyond them; the phase advances "
        "by dt / cycle each step under a moving command (above rewards.min_command) and "
        "stops under a standing one, where the contact term asks for both feet down; "
        "instead of clock_period_s and stance_fraction"))

    @model_validator(mode="after")
    def _one_clock(self) -> GaitConfig:
        rows = self.cadence
        if rows is None:
            return self
        if self.clock_period_s is not None:
            raise ValueError("cadence: a clock that follows the command replaces "
                             "clock_period_s; set one of them")
        speeds = [r[0] for r in rows]
        if len(rows) < 2 or speeds != sorted(set(speeds)):
            raise ValueError("cadence: at least two rows (speed, cycle, stance) by rising speed")
        for v, cycle, stance in rows:
            if v < 0 or cycle <= 0 or not 0 < stance < 1:
                raise ValueError(f"cadence row {[v, cycle, stance]}: needs speed >= 0, "
                                 "cycle > 0 s and 0 < stance fraction < 1")
        return self

    @property
    def clocked(self) -> bool:
        """Whether the policy has a gait clock (either kind)."""
        return self.clock_period_s is not None or self.cadence is not None

    @property
    def nominal_period_s(self) -> float | None:
        """The fixed period, or the cadence's slowest cycle; None without a clock (where a
        layout only asks whether there is one)."""
        return self.clock_period_s if self.cadence is None else self.cadence[0][1]


class RandomizationConfig(BaseModel):
    """Per-environment ranges, drawn at construction (and per episode with `per_episode`)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    enabled: bool = False
    friction: tuple[float, float] = (0.5, 1.25)
    restitution_damping_ratio: tuple[float, float] = (0.8, 1.0)  # solref[1] of floor contacts
    joint_friction_nm: tuple[float, float] = (0.0, 2.0)
    mass_scale: tuple[float, float] = (0.9, 1.1)
    inertia_scale: tuple[float, float] = (0.9, 1.1)  # joint armature ("joint inertia")
    kp_scale: tuple[float, float] = (0.9, 1.1)
    kd_scale: tuple[float, float] = (0.9, 1.1)
    motor_strength: tuple[float, float] = (0.9, 1.1)  # scales the effort limits
    push_interval_s: tuple[float, float] = (4.0, 8.0)
    push_velocity_m_s: float = 0.5  # max horizontal base velocity change per push
    pushes: bool = False
    push_curriculum: bool = Field(False, description=(
        "a kick level per environment (its max per axis), starting at "
        "push_curriculum_start_m_s: + push_curriculum_step_m_s after each kick survived (to "
        "the next kick or the time-out), - step x target / (1 - target) at each fall, so it "
        "settles where push_curriculum_target of the kicks are survived; within 0 and "
        "push_velocity_m_s (sim.randomization.Pushes)"))
    push_curriculum_start_m_s: float = Field(0.2, ge=0)
    push_curriculum_step_m_s: float = Field(0.02, gt=0)
    push_curriculum_target: float = Field(0.75, gt=0, lt=1)
    per_episode: bool = Field(False, description=(
        "draw new physics for every episode (else once per environment at construction)"))
    pool_size: int = Field(0, ge=0, description=(
        "0: one model copy per environment; K > 0: K randomised variants shared by the "
        "environments, each taking a random one at its reset (per_episode) and a variant no "
        "environment uses drawing new physics"))

    @model_validator(mode="after")
    def _curriculum_starts_within_the_max(self) -> RandomizationConfig:
        if self.push_curriculum and self.push_curriculum_start_m_s > self.push_velocity_m_s:
            raise ValueError(f"push_curriculum_start_m_s {self.push_curriculum_start_m_s} is "
                             f"above push_velocity_m_s {self.push_velocity_m_s}, the levels' max")
        return self


class ReferenceConfig(BaseModel):
    """How reference motions are sampled (resets, critic, commands in reference mode)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    sampling: Literal["clip", "frame"] = Field("frame", description=(
        "clip: label, then a clip by count, then a frame; frame: label, then a frame of it "
        "over all clips (by duration), frames slower than stand_speed_m_s labelled stand"))
    stand_speed_m_s: float = Field(0.25, ge=0)
    mirror: bool = Field(False, description=(
        "add a left-right mirrored copy of every clip (joint map from the model's geometry)"))
    straighten: bool = Field(False, description=(
        "take each clip's mean yaw rate out (hmimic.sim.straighten): the critic then sees "
        "curving walks as straight ones; base-frame features other than the turn unchanged"))
    label_probabilities: dict[str, float] | None = Field(None, description=(
        "the reference mix (label -> probability, renormalised; absent or 0: unused); None: "
        "the dataset index's"))


class EnvConfig(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    num_envs: int = Field(64, ge=1)
    nthread: int = Field(2, ge=0, description="MuJoCo rollout threads (0: calling thread)")
    backend: Literal["mujoco", "warp"] = Field("mujoco", description=(
        "simulator behind the batch API (hmimic.sim.backend): mujoco (CPU MuJoCo, nthread "
        "threads) or warp (MuJoCo Warp on `device`; the optional extra .[gpu])"))
    device: str = Field("cpu", description="the warp backend's Warp device: cpu, cuda, cuda:N")
    episode_length_s: float = 20.0
    min_base_height_m: float | None = Field(None, description=(
        "fall below this base height; None: the robot spec's termination_height_m"))
    max_joint_vel_rad_s: float = 100.0  # beyond this a state counts as unstable
    terminations: tuple[str, ...] = Field(DEFAULT_TERMINATIONS, description=(
        "the fall conditions that end an episode (hmimic.sim.terminations.TERMINATIONS): "
        "base_height (the base below min_base_height_m above the ground), body_contact (a "
        "body but the soles touching the terrain)"))
    reference_init_prob: float = 0.5  # reset into reference frames (RSI), else the stand pose
    observations: tuple[str, ...] = Field(DEFAULT_OBSERVATIONS, description=(
        "the actor's (and value function's) observation terms in order "
        "(hmimic.sim.obs_terms.OBSERVATION_TERMS; the paper's by default; the gait clock "
        "appended where gait.clock_period_s is set)"))
    events: tuple[str, ...] = Field(DEFAULT_EVENTS, description=(
        "the events run at start-up, each step, each episode's end and each reset, in order "
        "(hmimic.sim.events.EVENT_TERMS): push (base kicks), physics (randomised physics); "
        "their parameters are env.randomization's"))
    style_features: tuple[str, ...] = Field(DEFAULT_STYLE_FEATURES, description=(
        "the motion critic's per-frame style feature terms in order "
        "(hmimic.sim.obs_terms.STYLE_TERMS), computed alike for the robot and the reference "
        "clips"))
    terrain: Literal["flat", "stairs", "rough"] = "flat"
    stair_height_m: float = 0.05
    sim: SimConfig = SimConfig()
    commands: CommandConfig = CommandConfig()
    rewards: RewardConfig = RewardConfig()
    randomization: RandomizationConfig = RandomizationConfig()
    reference: ReferenceConfig = ReferenceConfig()
    gait: GaitConfig = GaitConfig()

    @field_validator("terminations")
    @classmethod
    def _known_terminations(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        check_known("termination", v, TERMINATIONS)
        return v

    @field_validator("observations", "style_features", "events")
    @classmethod
    def _known_terms(cls, v: tuple[str, ...], info) -> tuple[str, ...]:
        tables: dict[str, dict[str, Any]] = {"observations": OBSERVATION_TERMS,
                                             "style_features": STYLE_TERMS,
                                             "events": EVENT_TERMS}
        table = tables[info.field_name]
        check_known("term", v, table)
        if len(set(v)) != len(v):
            raise ValueError("each term once")
        if not v and info.field_name != "events":
            raise ValueError("at least one term")
        return v

    @model_validator(mode="after")
    def _gait_terms_need_a_clock(self) -> EnvConfig:
        w = self.rewards
        if (w.gait_contact or w.swing_height) and not self.gait.clocked:
            raise ValueError("rewards.gait_contact and rewards.swing_height score the feet "
                             "against a gait clock: set gait.clock_period_s or gait.cadence")
        if GAIT_CLOCK in self.observations and not self.gait.clocked:
            raise ValueError(f"observations: {GAIT_CLOCK} needs gait.clock_period_s or "
                             "gait.cadence")
        return self
