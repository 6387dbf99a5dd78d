"""Shared by the stages (not a stage): `--robot` resolution, robot specs read from files and
artifacts, and the check that an input artifact was made for the robot in use.

`--robot` takes a bundled name (`jaxon`, `g1`: `hmimic/data/robots/*.yaml`), a spec YAML, or a
model file (URDF / MJCF). A model file whose name is a bundled spec's model gets that spec;
another one gets a minimal spec (every unlocked joint actuated, no roles: enough for `robot
info`, not for `bind`). A spec's `model` is relative to the data directory unless absolute.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from hmimic.errors import ConfigError, InputFileError
from hmimic.io.artifacts import portable_path, read_yaml_file, sha256_file
from hmimic.io.datadir import default_robot_urdf, resolve_data_dir
from hmimic.io.package_data import package_names, package_text
from hmimic.io.robot_files import read_pinocchio_model
from hmimic.robot.model import RobotModel, load_robot
from hmimic.robot.spec import (
    SPEC_SCHEMA,
    ResolvedRobot,
    RobotSpec,
    minimal_spec,
    spec_from_dict,
    spec_from_yaml,
)

DEFAULT_ROBOT = "jaxon"
ROBOT_HELP = ("Robot: a bundled name (jaxon, g1), a robot spec YAML or a model file (URDF/MJCF); "
              "default: the input artifact's robot, else jaxon")
#: the same for commands that read no artifact (robot info/export, bench sim and retarget)
ROBOT_HELP_NO_INPUT = ("Robot: a bundled name (jaxon, g1), a robot spec YAML or a model file "
                       "(URDF/MJCF) [default: jaxon]")


def bundled_names() -> list[str]:
    return package_names("robots", ".yaml")


def bundled_spec(name: str) -> RobotSpec:
    names = bundled_names()
    if name not in names:
        raise ConfigError(f"--robot: unknown robot {name!r}; bundled: {', '.join(names)} (or give "
                          "a spec YAML or a URDF/MJCF file)")
    return _bundled_spec(name)


@functools.cache  # package data: parsed once per process (specs are frozen)
def _bundled_spec(name: str) -> RobotSpec:
    return spec_from_yaml(package_text(f"robots/{name}.yaml"), f"hmimic/data/robots/{name}.yaml")


def _model_file(spec: RobotSpec, data_dir: Path | None) -> Path:
    p = Path(spec.model)
    if p.is_absolute():
        if not p.is_file():
            raise InputFileError(p, f"robot spec {spec.name}: model file not found")
        return p
    return default_robot_urdf(resolve_data_dir(data_dir), spec.model)


def _spec_for_model_file(path: Path) -> RobotSpec:
    for name in bundled_names():
        spec = bundled_spec(name)
        if Path(spec.model).name == path.name:
            return spec
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise InputFileError(path, f"not valid XML ({e.msg})", e.position[0]) from None
    body = root.find("link") if root.tag == "robot" else root.find("worldbody/body")
    if body is None or not body.get("name"):
        raise InputFileError(path, "no root link/body found")
    return minimal_spec(portable_path(path), str(body.get("name")))


def resolve_robot(ref: str | Path | None, data_dir: Path | None = None) -> ResolvedRobot:
    """`--robot` (see the module docstring); None: JAXON."""
    text = DEFAULT_ROBOT if ref is None else str(ref)
    p = Path(text)
    if p.suffix.lower() in (".yaml", ".yml"):
        if not p.is_file():
            raise ConfigError(f"{p}: robot spec not found")
        spec = spec_from_dict(read_yaml_file(p, "robot spec"), str(p))
        if not Path(spec.model).is_absolute() and (p.parent / spec.model).is_file():
            spec = spec.model_copy(update={"model": str((p.parent / spec.model).resolve())})
    elif p.suffix.lower() in (".urdf", ".xml", ".mjcf"):
        if not p.is_file():
            raise InputFileError(p, "robot model file not found")
        return ResolvedRobot(spec=_spec_for_model_file(p), model_path=str(p))
    else:
        spec = bundled_spec(text)
    return ResolvedRobot(spec=spec, model_path=str(_model_file(spec, data_dir)))


def load_model(robot: ResolvedRobot) -> RobotModel:
    """The robot's pinocchio description (model file read here, reduced in hmimic.robot), read
    once per command: the same spec and unchanged model file give the same object (callers
    only read it)."""
    path = Path(robot.model_path)
    return _load_model(robot.spec.model_dump_json(), str(path), path.stat().st_mtime_ns
                       if path.is_file() else 0)


@functools.lru_cache(maxsize=8)
def _load_model(spec_json: str, model_path: str, mtime_ns: int) -> RobotModel:
    spec = RobotSpec.model_validate_json(spec_json)
    full = read_pinocchio_model(spec.model_format, model_path)
    return load_robot(spec, full, model_path)


def robot_record(model: RobotModel) -> dict[str, Any]:
    """What artifacts store about their robot: the resolved spec and the model file's hash."""
    return {"schema": SPEC_SCHEMA, "spec": model.spec.model_dump(mode="json"),
            "model_file": portable_path(model.urdf_path),
            "model_sha256": sha256_file(Path(model.urdf_path))}


def recorded_spec(record: dict[str, Any] | None, source: str) -> RobotSpec | None:
    """The spec an artifact recorded (None for artifacts from before the spec)."""
    return spec_from_dict(record.get("spec"), f"{source}: robot") if record else None


def robot_from_record(record: dict[str, Any] | None, source: str,
                      data_dir: Path | None = None) -> ResolvedRobot | None:
    """The robot an artifact recorded, its model file found on this machine."""
    spec = recorded_spec(record, source)
    if spec is None or record is None:
        return None
    recorded_file = Path(str(record.get("model_file", "")))
    if record.get("model_file") and recorded_file.is_file():
        return ResolvedRobot(spec=spec, model_path=str(recorded_file))
    return ResolvedRobot(spec=spec, model_path=str(_model_file(spec, data_dir)))


def robot_for_input(explicit: ResolvedRobot | None, recorded: ResolvedRobot | None,
                    source: str,
                    data_dir: Path | None = None) -> ResolvedRobot:
    """The robot of an input artifact; an explicit `--robot` must be that same robot."""
    if explicit is None:
        return recorded or resolve_robot(None, data_dir)
    chosen = explicit
    if recorded is not None and not recorded.same_robot(chosen.spec):
        raise ConfigError(f"{source}: made for robot {recorded.spec.name!r} "
                          f"({len(recorded.spec.actuated_joints or ())} joints), but --robot is "
                          f"{chosen.spec.name!r}; make it again for that robot")
    if recorded is not None:  # the recorded spec (resolved joints), the chosen model file
        return ResolvedRobot(spec=recorded.spec, model_path=chosen.model_path)
    return chosen
