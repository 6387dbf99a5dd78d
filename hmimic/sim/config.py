"""Typed configuration of the MuJoCo model and environment (stored resolved in outputs)."""

from __future__ import annotations

from typing import Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field

T = TypeVar("T")


class PdGain(BaseModel):
    """PD gains for the joints whose names start with `prefix` (first match wins); an override
    of the robot spec's actuator gains (runs from before the spec stored JAXON's here)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    prefix: str
    kp: float = Field(gt=0, description="[N m / rad]")
    kd: float = Field(ge=0, description="[N m s / rad]")



class SimConfig(BaseModel):
    """Physics and model-building options (exposed so a sim-to-sim test can change them)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    timestep_s: float = Field(0.005, gt=0)
    substeps: int = Field(4, ge=1, description="physics steps per policy step (50 Hz at 5 ms)")
    integrator: Literal["implicitfast", "implicit", "Euler", "RK4"] = "implicitfast"
    solver_iterations: int = Field(50, ge=1)
    ls_iterations: int = Field(20, ge=1)
    cone: Literal["pyramidal", "elliptic"] = "pyramidal"
    impratio: float = Field(1.0, ge=1.0)
    contact_solref: tuple[float, float] = (0.02, 1.0)  # contact softness (timeconst, damping)
    floor_friction: float = Field(1.0, gt=0)
    joint_frictionloss: float = Field(0.0, ge=0, description="[N m]")
    armature: Literal["vrml", "none"] = Field("vrml", description=(
        "vrml: rotor inertia from the robot's rotor model (the spec's armature_kgm2, else "
        "JAXON's VRML gear_ratio^2 x rotor inertia); none: no armature"))
    actuator: Literal["position", "dcmotor"] = Field("position", description=(
        "joint actuator law (hmimic.sim.actuators): position, the PD servo within a constant "
        "effort box; dcmotor, the same PD law with a DC motor's torque-speed envelope (the "
        "driving torque falls to zero at the joint's velocity limit, braking capped at the "
        "effort limit)"))
    gains: tuple[PdGain, ...] | None = Field(None, description=(
        "override of the robot spec's actuator gains by joint-name prefix (first match wins); "
        "joints no prefix matches, and None, keep the spec's"))

    def gain_for(self, joint: str, spec_gain: T) -> PdGain | T:
        """The first override whose prefix `joint` starts with, else the spec's gain."""
        for g in self.gains or ():
            if joint.startswith(g.prefix):
                return g
        return spec_gain
