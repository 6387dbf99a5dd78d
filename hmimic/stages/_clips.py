"""Shared by the stages (not a stage): a BVH clip read, bound to the robot and set up for the
IK (`retarget` solves it; `bench retarget` times it against mink)."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hmimic.errors import ConfigError
from hmimic.io.binding_artifact import load_binding
from hmimic.io.bvh import BvhClip, read_bvh
from hmimic.io.package_data import package_yaml
from hmimic.io.robot_files import hull_file, mjcf_geom_points, read_hull
from hmimic.retarget.config import RetargetConfig
from hmimic.retarget.ik import IkProblem, build_ik
from hmimic.retarget.pipeline import RobotLimits, is_tpose_frame
from hmimic.robot.kinematics import tree_from_robot
from hmimic.robot.model import RobotModel
from hmimic.robot.spec import Foot, ResolvedRobot
from hmimic.skeleton.binding import Binding
from hmimic.skeleton.families import families_from_mapping
from hmimic.skeleton.sides import bind_skeleton
from hmimic.skeleton.tree import skeleton_from_bvh
from hmimic.stages._robot import load_model, robot_from_record
from hmimic.stages._sim import robot_sibling


@dataclass(frozen=True)
class ClipJob:
    bvh: Path
    robot: ResolvedRobot
    out: Path
    binding: Path | None
    config: RetargetConfig
    force: bool


def _bvh_units(job: ClipJob) -> tuple[str | None, str]:
    """The unit and up axis of the clip: its binding's (bind detected or was told), else
    detected unit and Y up."""
    if job.binding is None:
        return None, "y"
    _, art = load_binding(job.binding)
    return art["source"].get("unit"), art["source"].get("up", "y")


def _binding_for(job: ClipJob, robot: RobotModel, skel, lines: dict[str, int]) -> Binding:
    if job.binding is not None:
        b, art = load_binding(job.binding)
        recorded = robot_from_record(art["robot"].get("record"), str(job.binding))
        if recorded is not None and not recorded.same_robot(robot.spec):
            raise ConfigError(f"{job.binding}: binds to robot {recorded.spec.name!r}, not "
                              f"{robot.spec.name!r} (--robot)")
        missing = [k.source for k in b.key_joints if k.source not in skel.names]
        if missing:
            raise ConfigError(f"{job.binding}: does not fit {job.bvh} (no joint {missing[0]!r})")
        return b
    rc = robot.config
    rc.require("roles", "retargeting")
    families = families_from_mapping(package_yaml("families.yaml"))
    return bind_skeleton(skel, robot, rc.roles, rc.end_effectors, families, None,
                         str(job.bvh), lines)[1]


def foot_points(robot: RobotModel, foot: Foot) -> np.ndarray | None:
    """Points of a foot's collision geometry in its link frame: the spec's geoms in the MJCF,
    else the link's convex hull (JAXON), else None."""
    if foot.geoms is not None:
        return mjcf_geom_points(robot.urdf_path, foot.link, foot.geoms)
    f = hull_file(robot_sibling(robot.urdf_path, robot.config.hull_dir), foot.link)
    return read_hull(f) if f is not None else None


def sole_corners(robot: RobotModel) -> np.ndarray:
    """(2, 4, 3) sole outline corners [m] in the sole frames: the bounding box of the foot's
    collision geometry (a 23 x 12 cm default where the robot has none)."""
    feet = robot.config.feet
    if feet is None:
        robot.config.require("feet", "retargeting (sole outlines)")
    assert feet is not None
    corners = []
    for foot in (feet.left, feet.right):
        v = foot_points(robot, foot)
        if v is not None:
            frame = robot.config.extra_frames.get(foot.sole)
            offset = np.array(frame.xyz) if frame is not None and frame.parent == foot.link \
                else np.zeros(3)
            lo, hi = v.min(axis=0) - offset, v.max(axis=0) - offset
        else:
            lo, hi = np.array([-0.1, -0.06, 0]), np.array([0.13, 0.06, 0])
        corners.append([[x, y, 0.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    return np.asarray(corners)


@functools.lru_cache(maxsize=8)  # one IK problem per robot and frame set, reused across clips
def _problem(robot_json: str, frames: tuple[str, ...], n_key: int, jit: bool,
             root_dofs: int) -> tuple[RobotModel, IkProblem]:
    robot = load_model(ResolvedRobot.model_validate_json(robot_json))
    tree = tree_from_robot(robot, list(frames))
    return robot, build_ik(tree, n_key, jit, root_dofs)


@dataclass
class PreparedClip:
    """A clip read and bound, with its robot, IK problem, limits and sole outlines."""

    clip: BvhClip
    skel: Any
    motion: Any
    binding: Binding
    robot: RobotModel
    problem: IkProblem
    limits: RobotLimits
    sole_corners_m: np.ndarray
    skip: int


def check_clip(job: ClipJob) -> None:
    """Read the clip and bind it (a malformed file, a missing joint or a bad binding raises the
    same one-line error retarget would), without solving anything: run on every input before
    the first output is written, so a bad clip leaves nothing behind."""
    clip = read_bvh(job.bvh)
    skel, _, _ = skeleton_from_bvh(clip, *_bvh_units(job))
    _binding_for(job, load_model(job.robot), skel, clip.joint_lines)


def prepare_clip(job: ClipJob) -> PreparedClip:
    clip = read_bvh(job.bvh)
    skel, motion, _ = skeleton_from_bvh(clip, *_bvh_units(job))
    binding = _binding_for(job, load_model(job.robot), skel, clip.joint_lines)
    frames = tuple([k.robot for k in binding.key_joints[1:]] +
                   [e.robot_frame for e in binding.end_effectors])
    robot, prob = _problem(job.robot.model_dump_json(), frames, len(binding.key_joints) - 1,
                           job.config.jit, 6 if job.config.root == "refine" else 0)
    lo, hi = robot.retarget_limits()
    lim = RobotLimits(lo, hi, robot.v_max, np.clip(robot.nominal_q, lo, hi),
                      robot.actuated_joints)
    return PreparedClip(clip, skel, motion, binding, robot, prob, lim,
                        sole_corners(robot), frames_to_skip(clip, job.config))


def frames_to_skip(clip: BvhClip, cfg: RetargetConfig) -> int:
    """1 when the clip starts with a conversion T-pose frame (config drop_tpose), else 0."""
    rot_cols = np.array([j.channel_start + k for j in clip.joints
                         for k, c in enumerate(j.channels) if c.endswith("rotation")])
    drop = cfg.drop_tpose
    return int(drop == "yes" or (drop == "auto" and is_tpose_frame(clip.motion[0], rot_cols)))
