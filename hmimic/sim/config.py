"""Typed configuration of the MuJoCo model and environment (stored resolved in outputs)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class PdGain(BaseModel):
    """PD gains for the joints whose names start with `prefix` (first match wins)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    prefix: str
    kp: float = Field(gt=0, description="[N m / rad]")
    kd: float = Field(ge=0, description="[N m s / rad]")


# Measured (tests/sim): with leg kp 2500 JAXON tips over backwards from the bent-knee stance
# within 2 s (hip, knee and ankle compliances in series fall below the pendulum's m g h of about
# 1,300 N m/rad); kp 5000 holds it. The effort limits clip the torque for large errors.
DEFAULT_GAINS = (
    PdGain(prefix="LLEG", kp=5000.0, kd=50.0),
    PdGain(prefix="RLEG", kp=5000.0, kd=50.0),
    PdGain(prefix="CHEST", kp=5000.0, kd=50.0),
    PdGain(prefix="LARM", kp=600.0, kd=6.0),
    PdGain(prefix="RARM", kp=600.0, kd=6.0),
)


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
    armature: Literal["vrml", "none"] = "vrml"  # gear_ratio^2 * rotor inertia from the VRML
    collision: Literal["primitives"] = "primitives"
    gains: tuple[PdGain, ...] = DEFAULT_GAINS

    def gains_for(self, joint: str) -> PdGain:
        for g in self.gains:
            if joint.startswith(g.prefix):
                return g
        raise KeyError(joint)
