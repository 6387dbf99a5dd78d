"""Stage `bind`: BVH skeleton + robot URDF -> binding artifact (JSON), PNG and summary."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from hmimic.errors import ConfigError
from hmimic.io.artifacts import make_meta, write_json
from hmimic.io.binding_artifact import make_binding_artifact
from hmimic.io.bvh import read_bvh
from hmimic.robot.config import RobotConfig, load_robot_config
from hmimic.robot.kinematics import fk_joints, tree_from_robot
from hmimic.robot.model import RobotModel, load_robot
from hmimic.skeleton.binding import Binding, TreeSide, build_binding, scaled_primitive
from hmimic.skeleton.binding_map import default_map, load_user_map, merge_maps
from hmimic.skeleton.families import Family, detect_family, known_families
from hmimic.skeleton.tree import Skeleton, UnitInfo, skeleton_from_bvh
from hmimic.viz.skeletons import binding_figure, save_figure


class BindConfig(BaseModel):
    """Resolved configuration of the bind stage (stored in the artifact)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    unit: Literal["m", "cm", "inch", "cmu"] | None = None  # None: detect from skeleton size
    up: Literal["y", "z"] = "y"  # up axis of the BVH file
    robot_config: str | None = None  # robot config YAML; None: bundled JAXON config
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


def source_side(skel: Skeleton) -> TreeSide:
    rest = skel.rest_positions_m()
    names = skel.names
    return TreeSide("source", names, {n: rest[i] for i, n in enumerate(names)},
                    {n: np.eye(3) for n in names},
                    {n: tuple(names[a] for a in skel.ancestors(i)) for i, n in enumerate(names)})


def robot_side(robot: RobotModel) -> TreeSide:
    names = tuple(robot.frame_names)
    rot, pos = robot.frame_poses(robot.nominal_q, list(names))
    return TreeSide("robot", names, {n: pos[i] for i, n in enumerate(names)},
                    {n: rot[i] for i, n in enumerate(names)},
                    {n: tuple(robot.frame_ancestors(n)) for n in names})


def resolve_map(skel: Skeleton, rcfg: RobotConfig, path: str | None, bvh: Path):
    family = detect_family(skel.names)
    user = load_user_map(path) if path else None
    if user is None or user["mode"] == "extend":
        if family is None:
            fams = ", ".join(f.name for f in known_families())
            raise ConfigError(f"{bvh}: the skeleton matches no known family ({fams}); pass "
                              "--binding MAP.yaml with key_joints [source joint, robot frame]")
        pairs, effs = default_map(family, rcfg.roles, rcfg.end_effectors)
        if user is not None:
            pairs, effs = merge_maps(pairs, effs, user)
        return family, pairs, effs
    return family, *merge_maps([], [], user)


def run_bind(bvh: Path, urdf: Path, out: Path, config: BindConfig,
             summary_path: Path | None = None) -> BindResult:
    clip = read_bvh(bvh)
    skel, _, unit = skeleton_from_bvh(clip, config.unit, config.up)
    rcfg = load_robot_config(config.robot_config)
    robot = load_robot(rcfg, urdf)
    family, pairs, effs = resolve_map(skel, rcfg, config.binding_map, bvh)
    src, rob = source_side(skel), robot_side(robot)
    binding = build_binding(pairs, effs, src, rob)
    inputs: dict[str, str | Path] = {"bvh": bvh, "urdf": urdf}
    if config.binding_map:
        inputs["binding_map"] = config.binding_map
    if config.robot_config:
        inputs["robot_config"] = config.robot_config
    resolved = config.model_dump() | {"unit": unit.unit}
    artifact = make_binding_artifact(
        binding, make_meta(resolved, inputs),
        source=_source_info(skel, unit, family, clip.fps, clip.num_frames),
        robot=_robot_info(robot))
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
    return {"name": robot.config.name, "urdf": robot.urdf_path,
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
    from hmimic.io.artifacts import atomic_path

    with atomic_path(png) as tmp:
        save_figure(fig, tmp)
