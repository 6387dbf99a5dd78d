"""Stage helpers for `hmimic robot info`: the loaded robot, its limits and rotor data."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hmimic.io.robot_files import read_vrml_model
from hmimic.robot.model import RobotModel
from hmimic.robot.spec import ResolvedRobot, observation_dim, style_dim
from hmimic.stages._clips import foot_points, sole_corners
from hmimic.stages._robot import load_model
from hmimic.stages._sim import robot_sibling


@dataclass
class RobotInfo:
    robot: RobotModel
    armature_kgm2: np.ndarray  # (n,) the rotor model's figure per joint, NaN where unknown
    rotor_source: str
    rotor_mass_kg: float | None  # the VRML main model's total mass (JAXON), for comparison
    observation_dim: int
    style_dim: int
    feet: list[str]  # one line per foot: sole frame, link, outline, geometry


def robot_info(r: ResolvedRobot) -> RobotInfo:
    robot = load_model(r)
    vrml_path = robot_sibling(r.model_path, r.spec.vrml)
    vrml = read_vrml_model(vrml_path) if vrml_path else None
    arm = np.full(robot.num_actuated, np.nan)
    for i, name in enumerate(robot.actuated_joints):
        group = r.spec.actuator_for(name) if r.spec.actuators else None
        if group is not None and group.armature_kgm2 is not None:
            arm[i] = group.armature_kgm2
        elif vrml is not None and name in vrml.joints:
            arm[i] = vrml.joints[name].armature_kgm2
    source = "VRML rotors" if vrml is not None else "robot spec"
    n = robot.num_actuated
    return RobotInfo(robot, arm, source, vrml.total_mass_kg if vrml else None,
                     observation_dim(n), style_dim(n), _feet(robot))


def _feet(robot: RobotModel) -> list[str]:
    feet = robot.config.feet
    if feet is None:
        return ["no feet in the spec (needed to simulate and retarget)"]
    corners = sole_corners(robot)
    out = []
    for k, foot in enumerate((feet.left, feet.right)):
        size = np.ptp(corners[k], axis=0) * 100
        pts = foot_points(robot, foot)
        geom = (f"{len(pts) // 8} geoms {foot.geoms!r}" if foot.geoms and pts is not None
                else "a box fitted to the link's convex hull")
        out.append(f"{foot.sole} on {foot.link}: sole {size[0]:.1f} x {size[1]:.1f} cm, {geom}")
    return out
