"""The robot spec: everything hmimic needs to know about a humanoid, in one typed object.

A spec names the model file (URDF or MJCF), which joints are locked and which are actuated (in
the model's order), extra frames (soles, toes, hands), the roles binding joins with a skeleton
family, end effectors, the feet (sole frame, foot link, collision geoms), the stand pose,
per-joint actuator figures (PD gains, effort and velocity limits, armature) and the termination
height. Observation and style sizes follow from the number of actuated joints.

Bundled specs live in `hmimic/data/robots/<name>.yaml`; the stage layer reads them (and user
YAMLs) and passes text or dicts here. Every artifact from bind to export records the resolved
spec (`RobotSpec.model_dump`), and each stage reads it back from its input artifact.
"""

from __future__ import annotations

import re
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from hmimic.errors import ConfigError

#: the schema of a recorded spec (artifacts store it next to the spec itself)
SPEC_SCHEMA = {"name": "hmimic.robot_spec", "version": 1}
MODEL_SUFFIXES = {".urdf": "urdf", ".xml": "mjcf", ".mjcf": "mjcf"}


class ExtraFrame(BaseModel):
    """A frame fixed to a link: `xyz` [m] and `rpy` [rad] in the parent link's frame."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    parent: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


class Foot(BaseModel):
    """One foot: the sole frame (on the ground plane in a flat stance), the link that carries the
    foot's collision geometry, and which geoms those are."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    sole: str = Field(description="frame at the sole (extra frame or model site)")
    link: str = Field(description="body of the foot's collision geoms")
    geoms: str | None = Field(None, description=(
        "regex of the model's foot collision geoms; None: one box fitted to the link's hull"))


class Feet(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    left: Foot
    right: Foot


class ActuatorGroup(BaseModel):
    """Actuator figures of the joints whose names match `joints` (a regex, full match; the first
    matching group wins). Unset limits come from the model file."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    joints: str
    kp: float = Field(gt=0, description="[N m / rad]")
    kd: float = Field(ge=0, description="[N m s / rad]")
    effort_nm: float | None = Field(None, gt=0, description="[N m]; None: the model's")
    velocity_rad_s: float | None = Field(None, gt=0, description="[rad/s]; None: the model's")
    armature_kgm2: float | None = Field(None, ge=0, description=(
        "reflected rotor inertia [kg m^2]; None: the rotor model (JAXON's VRML) or the model's"))


class RobotSpec(BaseModel):
    """A humanoid as hmimic uses it (see the module docstring)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    name: str
    model: str = Field(description="URDF or MJCF path, relative to the data dir unless absolute")
    vrml: str | None = Field(None, description="OpenHRP main model with rotor data, optional")
    hull_dir: str | None = Field(None, description="folder of per-link convex hulls, optional")
    base_link: str
    locked_joints: dict[str, float] = Field(default_factory=dict)
    actuated_joints: tuple[str, ...] | None = Field(None, description=(
        "the actuated joints in the model's order; None: every unlocked 1-DoF joint (recorded "
        "specs carry the resolved list, checked against the model on load)"))
    nominal_q: dict[str, float] = Field(default_factory=dict)
    extra_frames: dict[str, ExtraFrame] = Field(default_factory=dict)
    roles: dict[str, str] = Field(default_factory=dict)
    end_effectors: dict[str, str] = Field(default_factory=dict)
    feet: Feet | None = None
    stand_q: dict[str, float] = Field(default_factory=dict, description="stand pose [rad]")
    retarget_q_limits: dict[str, tuple[float, float]] = Field(default_factory=dict, description=(
        "[lower, upper] per joint [rad] for the retargeting IK only, inside the model's limits: "
        "a human's range where the robot's is wider (an elbow that bends one way)"))
    actuators: tuple[ActuatorGroup, ...] = ()
    termination_height_m: float = Field(0.5, gt=0, description="a base lower than this fell")

    @property
    def model_format(self) -> str:
        for suffix, fmt in MODEL_SUFFIXES.items():
            if self.model.lower().endswith(suffix):
                return fmt
        raise ConfigError(f"robot spec {self.name}: field 'model': {self.model!r} is neither a "
                          "URDF (.urdf) nor an MJCF (.xml) file")

    def actuator_for(self, joint: str) -> ActuatorGroup:
        for g in self.actuators:
            if re.fullmatch(g.joints, joint):
                return g
        raise ConfigError(f"robot spec {self.name}: field 'actuators': no group matches joint "
                          f"{joint!r}")

    def require(self, field: str, purpose: str) -> None:
        """A clear error when a spec without `field` is used for `purpose`."""
        if not getattr(self, field):
            raise ConfigError(f"robot spec {self.name}: field {field!r} is empty; {purpose} "
                              "needs it (write a spec YAML, see hmimic/data/robots/jaxon.yaml)")


def observation_dim(num_joints: int) -> int:
    """Actor observation size: angular velocity, command, gravity (3 each) + q, dq, last action."""
    return 9 + 3 * num_joints


def style_dim(num_joints: int) -> int:
    """Style feature size: height (1), linear and angular velocity, gravity (3 each), q, dq,
    both feet (6)."""
    return 16 + 2 * num_joints


def _format_validation(err: ValidationError, source: str) -> str:
    e = err.errors()[0]
    loc = ".".join(str(x) for x in e["loc"])
    return f"{source}: field {loc!r}: {e['msg']}"


def spec_from_dict(raw: Any, source: str) -> RobotSpec:
    """Validate a spec mapping; `source` names it in errors (file or artifact)."""
    if not isinstance(raw, dict):
        raise ConfigError(f"{source}: expected a mapping at the top level")
    try:
        return RobotSpec.model_validate(raw)
    except ValidationError as e:
        raise ConfigError(_format_validation(e, source)) from None


def spec_from_yaml(text: str, source: str) -> RobotSpec:
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"{source}:{mark.line + 1}" if mark is not None else source
        problem = " ".join(str(getattr(e, "problem", None) or e).split())
        raise ConfigError(f"{where}: invalid YAML ({problem})") from None
    return spec_from_dict(raw, source)


def minimal_spec(model: str, base_link: str) -> RobotSpec:
    """A spec for a bare model file: every unlocked joint actuated, no roles or feet yet."""
    stem = re.sub(r"\.(urdf|xml|mjcf)$", "", model.replace("\\", "/").rsplit("/", 1)[-1])
    return RobotSpec(name=stem, model=model, base_link=base_link)


class ResolvedRobot(BaseModel):
    """A spec and the model file it was resolved to on this machine."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)
    spec: RobotSpec
    model_path: str

    def same_robot(self, other: RobotSpec) -> bool:
        """Same name and (where both are known) the same actuated joints in the same order."""
        a, b = self.spec.actuated_joints, other.actuated_joints
        return self.spec.name == other.name and (a is None or b is None or tuple(a) == tuple(b))
