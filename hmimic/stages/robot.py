"""Stage helpers for `hmimic robot info`: the loaded robot, its limits and rotor data."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from hmimic.robot.config import load_robot_config
from hmimic.robot.model import RobotModel, load_robot
from hmimic.robot.vrml import VrmlModel, read_vrml_model
from hmimic.stages.common import robot_sibling


@dataclass
class RobotInfo:
    robot: RobotModel
    vrml: VrmlModel | None


def robot_info(urdf: Path, robot_config: str | None = None) -> RobotInfo:
    cfg = load_robot_config(robot_config)
    robot = load_robot(cfg, urdf)
    vrml_path = robot_sibling(urdf, cfg.vrml)
    return RobotInfo(robot, read_vrml_model(vrml_path) if vrml_path else None)
