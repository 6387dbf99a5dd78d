"""Typed robot description config (one YAML per robot; JAXON's ships in `hmimic/data`)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from hmimic.errors import ConfigError


class ExtraFrame(BaseModel):
    """A frame fixed to a link: `xyz` [m] and `rpy` [rad] in the parent link's frame."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    parent: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


class RobotConfig(BaseModel):
    """Which joints are actuated, extra frames, semantic roles and end effectors of a robot."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    name: str
    urdf: str = Field(description="URDF path, relative to the data dir unless absolute")
    vrml: str | None = Field(None, description="OpenHRP main model with rotor data, optional")
    hull_dir: str | None = Field(None, description="folder of per-link convex hulls, optional")
    base_link: str
    locked_joints: dict[str, float] = Field(default_factory=dict)
    nominal_q: dict[str, float] = Field(default_factory=dict)
    extra_frames: dict[str, ExtraFrame] = Field(default_factory=dict)
    roles: dict[str, str] = Field(default_factory=dict)
    end_effectors: dict[str, str] = Field(default_factory=dict)
    stand_q: dict[str, float] = Field(default_factory=dict, description="stand clip pose [rad]")


def _format_validation(err: ValidationError, source: str) -> str:
    e = err.errors()[0]
    loc = ".".join(str(x) for x in e["loc"])
    return f"{source}: field {loc!r}: {e['msg']}"


def load_robot_config(path: str | Path | None = None) -> RobotConfig:
    """Load a robot config YAML; None gives the bundled JAXON config."""
    if path is None:
        text = resources.files("hmimic.data").joinpath("jaxon.yaml").read_text()
        source = "hmimic/data/jaxon.yaml"
    else:
        p = Path(path)
        if not p.is_file():
            raise ConfigError(f"{p}: robot config not found")
        text, source = p.read_text(), str(p)
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"{source}: invalid YAML ({e})") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{source}: expected a mapping at the top level")
    try:
        return RobotConfig.model_validate(raw)
    except ValidationError as e:
        raise ConfigError(_format_validation(e, source)) from None
