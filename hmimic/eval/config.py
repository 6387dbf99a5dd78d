"""Typed configuration of the evaluate stage (stored resolved in summary.json)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, field_validator

from hmimic.errors import check_known

PROTOCOLS = ("sweep", "gait", "turn", "push", "stand", "stairs", "sim2sim")
# run when named (or with `all`), not by default: issue 39's sweep up and back down with the
# step sequences (about 5 min for a 3.5 m/s top on 2 cores), and the sweep in the standalone
# runner under nine physics setups
EXTRA_PROTOCOLS = ("transitions", "sim2sim_sweep")
ALL_PROTOCOLS = PROTOCOLS + EXTRA_PROTOCOLS


class EvaluateConfig(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    protocols: tuple[str, ...] = PROTOCOLS
    seed: int = 12345
    envs: int = Field(8, ge=1, description=(
        "environments per batch (sweep, turn, stairs, transitions); gait: envs // 4 per clip, "
        "at least 2"))
    push_reps: int = Field(2, ge=1, description="episodes per push-matrix cell")
    push_speeds_m_s: tuple[float, ...] = Field((0.5,), description=(
        "push: the forward speeds kicked while moving, beside standing (above 1 m/s the command "
        "ramps up at 0.5 m/s^2 first; issue 39 reports 1.0 and 2.5)"))
    transition_episodes: int = Field(32, ge=1, description=(
        "transitions: randomised episodes per step sequence"))
    stand_episodes: int = Field(32, ge=1, description=(
        "stand: 20 s episodes standing under the standard random pushes"))
    v_max: float | None = Field(None, gt=0, description=(
        "sweep and transitions top speed [m/s]; None: the run's commanded upper bound"))
    video: bool = False
    heading_hold_gain: float | None = Field(None, gt=0, description=(
        "gait: a joystick's heading mode, yaw-rate command = gain x heading error [1/s], capped "
        "at 0.5 rad/s (hmimic.eval.rollout.heading_hold); None: open loop, yaw command 0"))

    @field_validator("protocols")
    @classmethod
    def _known(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        check_known("protocol", v, ALL_PROTOCOLS, also="all")
        return v
