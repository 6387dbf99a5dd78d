"""Stage `bind`: BVH skeleton + robot (spec and model file) -> binding artifact (JSON, with the
robot's resolved spec), PNG and summary."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from hmimic.errors import ConfigError
from hmimic.io.artifacts import make_meta, portable_path, read_yaml_file, write_json
from hmimic.io.binding_artifact import make_binding_artifact
from hmimic.io.bvh import read_bvh
from hmimic.io.package_data import package_yaml
from hmimic.robot.kinematics import fk_joints, tree_from_robot
from hmimic.robot.model import RobotModel
from hmimic.robot.spec import ResolvedRobot
from hmimic.skeleton.binding import Binding, TreeSide, scaled_primitive
from hmimic.skeleton.binding_map import parse_user_map
from hmimic.skeleton.families import Family, families_from_mapping
from hmimic.skeleton.sides import bind_skeleton
from hmimic.skeleton.tree import Skeleton, UnitInfo, skeleton_from_bvh
from hmimic.stages._files import save_fig
from hmimic.stages._robot import load_model, resolve_robot, robot_record
from hmimic.viz.skeletons import binding_figure


class BindConfig(BaseModel):
    """Resolved configuration of the bind stage (stored in the artifact)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    unit: Literal["m", "cm", "inch", "cmu"] | None = None  # None: detect from skeleton size
    up: Literal["y", "z"] = "y"  # up axis of the BVH file
    binding_map: str | None = None  # user key-joint map YAML; None: the family default
    plot: bool = True


@dataclass
class BindResult:
    binding: Binding
    artifact: dict[str, Any]
    output: Path
    png: Path | None
    family: str | None
    unit: UnitInfo
    summary: dict[str, Any]


def bundled_families() -> tuple[Family, ...]:
    return families_from_mapping(package_yaml("families.yaml"))


def read_user_map(path: str | Path | None) -> dict[str, Any] | None:
    """A user key-joint map YAML (`--binding MAP.yaml`), validated; None without one."""
    if path is None:
        return None
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: binding map not found")
    return parse_user_map(read_yaml_file(p, "binding map"), str(p))


def run_bind(bvh: Path, robot_ref: ResolvedRobot | None, out: Path,
             config: BindConfig, summary_path: Path | None = None) -> BindResult:
    clip = read_bvh(bvh)
    skel, _, unit = skeleton_from_bvh(clip, config.unit, config.up)
    user_map = read_user_map(config.binding_map)  # the input files first, then the robot
    resolved_robot = robot_ref or resolve_robot(None)  # None: the default robot
    robot = load_model(resolved_robot)
    rcfg = robot.config
    rcfg.require("roles", "binding")
    family, binding, src, rob = bind_skeleton(
        skel, robot, rcfg.roles, rcfg.end_effectors, bundled_families(),
        user_map, str(bvh), clip.joint_lines, config.binding_map)
    inputs: dict[str, str | Path] = {"bvh": bvh, "robot_model": Path(robot.urdf_path)}
    if config.binding_map:
        inputs["binding_map"] = config.binding_map
    resolved = config.model_dump() | {"unit": unit.unit}
    artifact = make_binding_artifact(
        binding, make_meta(resolved, inputs),
        source=_source_info(skel, unit, family, clip.fps, clip.num_frames) | {"up": config.up},
        robot=_robot_info(robot) | {"record": robot_record(robot)})
    png = out.with_suffix(".png") if config.plot else None
    if png is not None:
        _plot(binding, skel, robot, src, rob, png, f"{bvh.name} -> {rcfg.name}")
    write_json(out, artifact)
    summary = make_summary(binding, out, png, family, unit)
    if summary_path is not None:
        write_json(summary_path, summary)
    return BindResult(binding, artifact, out, png, family.name if family else None, unit, summary)


def _source_info(skel: Skeleton, unit: UnitInfo, family: Family | None, fps: float,
                 frames: int) -> dict[str, Any]:
    return {"family": family.name if family else None, "unit": unit.unit,
            "metres_per_unit": unit.metres_per_unit, "unit_detected": unit.detected,
            "fps": fps, "frames": frames, "joints": list(skel.names),
            "parents": skel.parents.tolist(), "offsets_m": skel.offsets_m.tolist()}


def _robot_info(robot: RobotModel) -> dict[str, Any]:
    return {"name": robot.config.name, "urdf": portable_path(robot.urdf_path),
            "actuated_joints": list(robot.actuated_joints), "nominal_q": robot.nominal_q.tolist(),
            "total_mass_kg": robot.total_mass_kg}


def make_summary(b: Binding, out: Path, png: Path | None, family: Family | None,
                 unit: UnitInfo) -> dict[str, Any]:
    keys = b.key_joints
    return {
        "key_joints": [[k.source, k.robot] for k in keys],
        "bones": [{"name": x.name, "source": [keys[x.parent].source, keys[x.child].source],
                   "robot": [keys[x.parent].robot, keys[x.child].robot],
                   "source_length_m": round(x.source_length_m, 6),
                   "robot_length_m": round(x.robot_length_m, 6), "ratio": round(x.ratio, 6)}
                  for x in b.bones],
        "end_effectors": [{"name": e.name, "source": e.source, "robot": e.robot_frame}
                          for e in b.end_effectors],
        "leg_ratio": round(b.leg_ratio, 6),
        "family": family.name if family else None,
        "unit": unit.unit,
        "output": str(out),
        "png": str(png) if png else None,
    }


def _plot(b: Binding, skel: Skeleton, robot: RobotModel, src: TreeSide, rob: TreeSide,
          png: Path, title: str) -> None:
    rest = skel.rest_positions_m() @ b.facing_rot.T
    tree = tree_from_robot(robot, frames=[])
    _, jp = fk_joints(tree, robot.nominal_q[None])
    rob_pos = np.vstack([np.zeros((1, 3)), jp[0]])
    rob_par = [-1] + [int(p) + 1 for p in tree.parents]
    key_src = [skel.index(k.source) for k in b.key_joints]
    prim_rob = np.stack([rob.rest_pos_m[k.robot] for k in b.key_joints])
    src_keys = np.stack([src.rest_pos_m[k.source] for k in b.key_joints])[None]
    prim_src = scaled_primitive(b, src_keys, prim_rob[None, 0])[0]
    key_rob = [int(np.argmin(np.linalg.norm(rob_pos - p, axis=1))) for p in prim_rob]
    fig = binding_figure(rest, skel.parents, key_src, rob_pos, rob_par, key_rob, prim_src,
                         prim_rob, [k.parent for k in b.key_joints], title)
    save_fig(fig, png, dpi=90)
