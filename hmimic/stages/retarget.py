"""Stage `retarget`: BVH clips -> one Parquet clip per input, quality report, dataset index."""

from __future__ import annotations

import functools
import hashlib
import json
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from hmimic.errors import ConfigError
from hmimic.io.artifacts import atomic_path, make_meta, sha256_file, write_json
from hmimic.io.binding_artifact import binding_to_dict, load_binding
from hmimic.io.bvh import BvhClip, read_bvh
from hmimic.io.clip_artifact import clip_frame, read_clip_meta, write_clip
from hmimic.retarget.config import RetargetConfig
from hmimic.retarget.ik import IkProblem, build_ik
from hmimic.retarget.pipeline import RobotLimits, is_tpose_frame, retarget_motion
from hmimic.retarget.stand import standstill
from hmimic.robot.config import load_robot_config
from hmimic.robot.kinematics import fk_joints, tree_from_robot
from hmimic.robot.model import RobotModel, load_robot
from hmimic.robot.vrml import read_hull
from hmimic.skeleton.binding import Binding, build_binding
from hmimic.skeleton.rotations import matrix_to_quat_wxyz
from hmimic.skeleton.tree import skeleton_from_bvh
from hmimic.stages.bind import resolve_map, robot_side, source_side
from hmimic.stages.common import robot_sibling
from hmimic.viz.filmstrip import filmstrip_figure
from hmimic.viz.skeletons import save_figure

MANIFEST = Path(__file__).resolve().parents[2] / "pipelines/clips.yaml"


@dataclass(frozen=True)
class ClipJob:
    bvh: Path
    urdf: Path
    out: Path
    binding: Path | None
    config: RetargetConfig
    force: bool


def _config_hash(cfg: RetargetConfig) -> str:
    return hashlib.sha256(cfg.model_dump_json().encode()).hexdigest()[:16]


def _up_to_date(job: ClipJob) -> dict[str, Any] | None:
    if job.force or not job.out.is_file():
        return None
    try:
        info = read_clip_meta(job.out)
    except Exception:
        return None
    ins = info["meta"]["inputs"]
    same = (ins.get("bvh", {}).get("sha256") == sha256_file(job.bvh)
            and ins.get("urdf", {}).get("sha256") == sha256_file(job.urdf)
            and info.get("config_hash") == _config_hash(job.config))
    return info["quality"] | {"skipped": True} if same else None


def _binding_for(job: ClipJob, robot: RobotModel, skel) -> Binding:
    if job.binding is not None:
        b, _ = load_binding(job.binding)
        missing = [k.source for k in b.key_joints if k.source not in skel.names]
        if missing:
            raise ConfigError(f"{job.binding}: does not fit {job.bvh} (no joint {missing[0]!r})")
        return b
    _, pairs, effs = resolve_map(skel, robot.config, None, job.bvh)
    return build_binding(pairs, effs, source_side(skel), robot_side(robot))


def _sole_corners(robot: RobotModel, urdf: Path) -> np.ndarray:
    hull_dir = robot_sibling(urdf, robot.config.hull_dir)
    corners = []
    for side in ("L", "R"):
        frame = robot.config.extra_frames[f"{side}_SOLE"]
        if hull_dir is not None and (hull_dir / f"{frame.parent}.wrl").is_file():
            v = read_hull(hull_dir / f"{frame.parent}.wrl")
            lo, hi = v.min(axis=0), v.max(axis=0)
        else:
            lo, hi = np.array([-0.1, -0.06, 0]), np.array([0.13, 0.06, 0])
        corners.append([[x, y, 0.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    return np.asarray(corners)


@functools.lru_cache(maxsize=8)  # one IK problem per robot and frame set, reused across clips
def _problem(urdf: Path, frames: tuple[str, ...], n_key: int, jit: bool,
             root_dofs: int) -> tuple[RobotModel, IkProblem]:
    robot = load_robot(load_robot_config(), urdf)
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


def prepare_clip(job: ClipJob) -> PreparedClip:
    clip = read_bvh(job.bvh)
    skel, motion, _ = skeleton_from_bvh(clip)
    binding = _binding_for(job, load_robot(load_robot_config(), job.urdf), skel)
    frames = tuple([k.robot for k in binding.key_joints[1:]] +
                   [e.robot_frame for e in binding.end_effectors])
    robot, prob = _problem(job.urdf, frames, len(binding.key_joints) - 1, job.config.jit,
                           6 if job.config.root == "refine" else 0)
    lim = RobotLimits(robot.q_lower, robot.q_upper, robot.v_max, robot.nominal_q,
                      robot.actuated_joints)
    return PreparedClip(clip, skel, motion, binding, robot, prob, lim,
                        _sole_corners(robot, job.urdf), frames_to_skip(clip, job.config))


def frames_to_skip(clip: BvhClip, cfg: RetargetConfig) -> int:
    """1 when the clip starts with a conversion T-pose frame (config drop_tpose), else 0."""
    rot_cols = np.array([j.channel_start + k for j in clip.joints
                         for k, c in enumerate(j.channels) if c.endswith("rotation")])
    drop = cfg.drop_tpose
    return int(drop == "yes" or (drop == "auto" and is_tpose_frame(clip.motion[0], rot_cols)))


def retarget_clip(job: ClipJob) -> dict[str, Any]:
    """Retarget one clip and write its Parquet file; returns the quality report."""
    skipped = _up_to_date(job)
    if skipped is not None:
        return skipped | {"clip": job.bvh.name, "output": str(job.out)}
    pc = prepare_clip(job)
    skel, binding, robot, skip = pc.skel, pc.binding, pc.robot, pc.skip
    out = retarget_motion(pc.motion, binding, pc.problem, pc.limits, pc.sole_corners_m,
                          job.config, skip)
    names = [("key", k.robot) for k in binding.key_joints[1:]]
    names += [("ee", e.robot_frame) for e in binding.end_effectors]
    df = clip_frame(out.t_s, out.root_pos_m, matrix_to_quat_wxyz(out.root_rot),
                    out.root_lin_vel_world_m_s, out.root_ang_vel_world_rad_s,
                    robot.actuated_joints, out.q, out.dq, names, out.frame_pos_world_m,
                    out.contact)
    speed = np.linalg.norm(out.root_lin_vel_world_m_s[:, :2], axis=1)
    quality = out.quality | {"clip": job.bvh.name, "dropped_first_frames": skip,
                             "speed_range_m_s": [float(np.percentile(speed, 10)),
                                                 float(np.percentile(speed, 90))]}
    inputs: dict[str, str | Path] = {"bvh": job.bvh, "urdf": job.urdf}
    if job.binding:
        inputs["binding"] = job.binding
    meta = {"meta": make_meta(job.config.model_dump(), inputs), "quality": quality,
            "config_hash": _config_hash(job.config), "binding": binding_to_dict(binding),
            "fps": job.config.fps, "quaternion_order": "wxyz"}
    write_clip(job.out, df, meta)
    png = job.out.with_suffix(".png") if job.config.filmstrip else None
    if png is not None:
        keys = [skel.index(k.source) for k in binding.key_joints]
        mask = np.zeros(len(skel.names), dtype=bool)
        for k in keys:
            mask[[k, *skel.ancestors(k)]] = True
        _filmstrip(out, skel.parents, mask, robot, png, f"{job.bvh.name} -> {robot.config.name}")
    return quality | {"output": str(job.out), "png": str(png) if png else None}


def _filmstrip(out, src_parents, src_mask, robot: RobotModel, png: Path, title: str) -> None:
    tree = tree_from_robot(robot, frames=[])
    _, jp = fk_joints(tree, out.q, out.root_rot, out.root_pos_m)
    rob = np.concatenate([out.root_pos_m[:, None], jp], axis=1)
    parents = [-1] + [int(p) + 1 for p in tree.parents]
    frames = [int(i) for i in np.linspace(0, len(out.q) - 1, 6)]
    fwd = out.root_rot[:, :2, 0].mean(axis=0)  # mean heading of the robot's root x axis
    heading = fwd / max(float(np.linalg.norm(fwd)), 1e-9)
    fig = filmstrip_figure(out.targets.src_pos_world_m, src_parents, rob, parents, out.t_s,
                           frames, title, heading, src_mask=src_mask)
    with atomic_path(png) as tmp:
        save_figure(fig, tmp)


def retarget_stand(urdf: Path, out: Path, cfg: RetargetConfig, duration_s: float
                   ) -> dict[str, Any]:
    """Write the synthesised stand clip (the robot config's stand_q held still)."""
    robot = load_robot(load_robot_config(), urdf)
    rc = robot.config
    keys = [f for role, f in rc.roles.items() if f != rc.base_link]
    effs = list(rc.end_effectors.values())
    tree = tree_from_robot(robot, keys + effs)
    soles = [rc.end_effectors[n] for n in cfg.feet]
    clip = standstill(tree, robot.stand_q(), soles, _sole_corners(robot, urdf), duration_s,
                      cfg.fps)
    n = len(clip.t_s)
    zeros3 = np.zeros((n, 3))
    names = [("key", k) for k in keys] + [("ee", e) for e in effs]
    df = clip_frame(clip.t_s, clip.root_pos_m, clip.root_quat_wxyz, zeros3, zeros3,
                    robot.actuated_joints, clip.q, np.zeros_like(clip.q), names,
                    clip.frame_pos_world_m, clip.contact)
    lo, hi = robot.q_lower, robot.q_upper
    quality = {"clip": "stand", "frames": n, "fps": cfg.fps, "synthesised": True,
               "duration_s": duration_s, "speed_range_m_s": [0.0, 0.0], "flagged": False,
               "joint_limit_violations": int(np.sum((clip.q < lo) | (clip.q > hi))),
               "joint_vel_limit_violations": 0, "penetration_max_m": 0.0}
    meta = {"meta": make_meta(cfg.model_dump() | {"stand_seconds": duration_s},
                              {"urdf": urdf}),
            "quality": quality, "config_hash": _config_hash(cfg), "fps": cfg.fps,
            "quaternion_order": "wxyz"}
    write_clip(out, df, meta)
    return quality | {"output": str(out)}


def load_manifest(path: Path = MANIFEST) -> dict[str, Any]:
    return yaml.safe_load(path.read_text())


def write_index(out_dir: Path, reports: list[dict[str, Any]], keep_flagged: bool,
                cfg: RetargetConfig | None = None) -> Path:
    man = load_manifest()
    clips = []
    for r in reports:
        stem = Path(r["clip"]).stem
        if r.get("flagged") and not keep_flagged:
            continue
        label = "stand" if r.get("synthesised") else man["labels"].get(stem, "unlabelled")
        clips.append({"clip": Path(r["output"]).name, "label": label,  # relative to the index
                      "speed_range_m_s": r.get("speed_range_m_s"), "frames": r["frames"],
                      "flagged": r.get("flagged", False)})
    inputs: dict[str, str | Path] = {"manifest": MANIFEST}
    inputs |= {Path(r["output"]).stem: Path(r["output"]) for r in reports}
    config = (cfg.model_dump() if cfg else {}) | {"keep_flagged": keep_flagged}
    index = {"schema": {"name": "hmimic.dataset_index", "version": 1},
             "meta": make_meta(config, inputs), "clips": clips,
             "label_probabilities": man["probabilities"]}
    path = out_dir / "index.json"
    write_json(path, index)
    return path


def run_retarget(clips: list[Path], urdf: Path, out_dir: Path, cfg: RetargetConfig,
                 bindings: list[Path] | None = None, jobs: int = 1, force: bool = False,
                 keep_flagged: bool = False,
                 progress: Callable[[dict[str, Any]], None] | None = None,
                 stand_seconds: float = 0.0) -> tuple[list[dict[str, Any]], Path]:
    if bindings and len(bindings) not in (1, len(clips)):
        raise ConfigError(f"--binding: give one file or one per clip ({len(clips)}), "
                          f"got {len(bindings)}")
    todo = [ClipJob(c, urdf, out_dir / f"{c.stem}.parquet",
                    (bindings[i] if len(bindings) > 1 else bindings[0]) if bindings else None,
                    cfg, force) for i, c in enumerate(clips)]
    reports = []
    if jobs > 1 and len(todo) > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for rep in pool.map(retarget_clip, todo):
                reports.append(rep)
                if progress:
                    progress(rep)
    else:
        for job in todo:
            rep = retarget_clip(job)
            reports.append(rep)
            if progress:
                progress(rep)
    if stand_seconds > 0:
        reports.append(retarget_stand(urdf, out_dir / "stand.parquet", cfg, stand_seconds))
    return reports, write_index(out_dir, reports, keep_flagged, cfg)


def dump_config(cfg: RetargetConfig) -> str:
    return json.dumps(cfg.model_dump(), indent=1)
