"""MuJoCo model of an MJCF robot (Unitree G1): the robot's own model, adapted as hmimic.sim.model
builds a URDF robot.

- the model file is read with MjSpec (includes expanded; mesh and texture folders made absolute,
  so the MJCF text compiles from anywhere);
- its actuators, sensors, keyframes and world geoms (floors) are removed; hmimic's floor, light,
  sites (the spec's extra frames the model lacks, `base_imu` at the base origin) and sensors
  (hmimic.sim.model.SENSORS) are added;
- its collision geoms (contype or conaffinity set) collide with the floor only; each foot's
  collision geoms must be the spec's `feet.*.geoms` regex on the foot link (the sole contact
  sensors take every collision geom of that link); visual geoms stay, without contacts;
- the spec's locked joints are removed (held at 0, as the URDF path fixes them); the remaining
  hinges must be the actuated joints in the spec's order, each with a position actuator
  (hmimic.sim.model.add_position_actuator): the spec's gains, effort limit (else the model's
  actfrcrange) and armature (else the model's); damping is the model's, frictionloss the
  SimConfig's where set, else the model's.
"""

from __future__ import annotations

import re
from pathlib import Path

import mujoco

from hmimic.errors import ConfigError
from hmimic.robot.spec import Foot, RobotSpec
from hmimic.sim.config import SimConfig
from hmimic.sim.model import (
    FLOOR_CONTYPE,
    ROBOT_CONTYPE,
    _feet,
    _options,
    add_floor,
    add_position_actuator,
    add_sites,
)


def build_mjcf_spec(path: str | Path, config: RobotSpec, joints: tuple[str, ...],
                    sim: SimConfig) -> mujoco.MjSpec:
    """The robot's MJCF as hmimic simulates it; `joints`: the resolved actuated joints."""
    path = Path(path)
    spec = mujoco.MjSpec.from_file(str(path))
    spec.modelname = config.name
    _absolute_asset_dirs(spec, path)
    _clear(spec)
    _check_free_base(spec, config)
    for name in config.locked_joints:
        spec.delete(_joint(spec, config, name))
    _options(spec, sim)
    add_floor(spec, sim)
    _collision_geoms(spec, config, sim.floor_friction)
    _actuators(spec, config, joints, sim)
    add_sites(spec, config)
    return spec


def _absolute_asset_dirs(spec: mujoco.MjSpec, path: Path) -> None:
    """Mesh and texture folders relative to the model file, written out absolute."""
    base = path.resolve().parent
    spec.meshdir = str(base / spec.meshdir)
    spec.texturedir = str(base / spec.texturedir)


def _clear(spec: mujoco.MjSpec) -> None:
    """Remove the model's actuators, sensors, keyframes, explicit contact pairs and world geoms
    (floors)."""
    for el in [*spec.actuators, *spec.sensors, *spec.keys, *spec.pairs, *spec.worldbody.geoms]:
        spec.delete(el)


def _check_free_base(spec: mujoco.MjSpec, config: RobotSpec) -> None:
    base = spec.body(config.base_link)
    if base is None:
        raise ConfigError(f"robot spec {config.name}: base_link {config.base_link!r} is not a "
                          "body of the MJCF")
    if not any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in base.joints):
        raise ConfigError(f"robot spec {config.name}: the MJCF's base body "
                          f"{config.base_link!r} has no free joint")


def _joint(spec: mujoco.MjSpec, config: RobotSpec, name: str) -> mujoco.MjsJoint:
    j = spec.joint(name)
    if j is None:
        raise ConfigError(f"robot spec {config.name}: no joint {name!r} in the MJCF")
    return j


def _is_collision(g: mujoco.MjsGeom) -> bool:
    return bool(g.contype or g.conaffinity)


def _collision_geoms(spec: mujoco.MjSpec, config: RobotSpec, friction: float) -> None:
    """The robot's collision geoms (under the base body) collide with the floor only, at the
    floor's friction."""
    feet = _feet(config)
    for foot in (feet.left, feet.right):
        _check_foot(spec, config, foot)
    for g in spec.body(config.base_link).find_all(mujoco.mjtObj.mjOBJ_GEOM):
        if _is_collision(g):
            g.contype, g.conaffinity = ROBOT_CONTYPE, FLOOR_CONTYPE
            g.friction = [friction, 0.005, 0.0001]


def _check_foot(spec: mujoco.MjSpec, config: RobotSpec, foot: Foot) -> None:
    """The foot link's collision geoms are exactly the spec's regex (the contact sensor's)."""
    where = f"robot spec {config.name}: feet, link {foot.link!r}"
    body = spec.body(foot.link)
    if body is None:
        raise ConfigError(f"{where}: no such body in the MJCF")
    if foot.geoms is None:
        raise ConfigError(f"{where}: an MJCF robot's foot needs `geoms` (a regex of its "
                          "collision geoms)")
    names = [g.name for g in body.geoms if _is_collision(g)]
    matched = [n for n in names if re.fullmatch(foot.geoms, n)]
    if not matched or len(matched) != len(names):
        raise ConfigError(f"{where}: its collision geoms {names} must all match {foot.geoms!r} "
                          "(the sole contact sensor counts every collision geom of the link)")


def _actuators(spec: mujoco.MjSpec, config: RobotSpec, joints: tuple[str, ...],
               sim: SimConfig) -> None:
    """A position actuator per actuated joint, in the spec's order (= the model's hinges)."""
    hinges = [j.name for j in spec.joints if j.type != mujoco.mjtJoint.mjJNT_FREE]
    if tuple(hinges) != tuple(joints):
        raise ConfigError(f"robot spec {config.name}: the MJCF's joints {hinges} are not the "
                          f"actuated joints {list(joints)} (1-DoF hinges in the model's order)")
    for name in joints:
        j = _joint(spec, config, name)
        if j.type != mujoco.mjtJoint.mjJNT_HINGE or not j.range[1] > j.range[0]:
            raise ConfigError(f"robot spec {config.name}: joint {name!r} must be a hinge with "
                              "a range")
        group = config.actuator_for(name)
        if sim.armature == "none":
            j.armature = 0.0
        elif group.armature_kgm2 is not None:
            j.armature = group.armature_kgm2
        if sim.joint_frictionloss > 0:
            j.frictionloss = sim.joint_frictionloss
        if group.effort_nm is not None:
            j.actfrcrange = [-group.effort_nm, group.effort_nm]
        elif not j.actfrcrange[1] > j.actfrcrange[0]:
            raise ConfigError(f"robot spec {config.name}: joint {name!r} has no effort limit "
                              "(actuators effort_nm, or the MJCF's actuatorfrcrange)")
        add_position_actuator(spec, j, sim.gain_for(name, group), sim.actuator,
                              group.velocity_rad_s)
