"""Stage `retarget`: BVH clips -> one Parquet clip per input, quality report, dataset index."""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from hmimic.errors import ConfigError, HmimicError, InputFileError
from hmimic.io.artifacts import make_meta, read_yaml_file, sha256_file, write_json
from hmimic.io.binding_artifact import binding_to_dict, load_binding
from hmimic.io.clip_artifact import clip_frame, read_clip_meta, write_clip
from hmimic.io.package_data import package_yaml
from hmimic.retarget.config import RetargetConfig
from hmimic.retarget.pipeline import retarget_motion
from hmimic.retarget.stand import standstill
from hmimic.robot.kinematics import fk_frames, fk_joints, tree_from_robot
from hmimic.robot.model import RobotModel
from hmimic.robot.spec import ResolvedRobot
from hmimic.skeleton.rotations import matrix_to_quat_wxyz
from hmimic.stages._clips import ClipJob, check_clip, prepare_clip, sole_corners
from hmimic.stages._files import locked_output, save_fig
from hmimic.stages._robot import (
    load_model,
    robot_for_input,
    robot_from_record,
    robot_record,
)
from hmimic.viz.filmstrip import filmstrip_figure

MANIFEST = "clips.yaml"  # the bundled clip manifest (hmimic/data/clips.yaml); --manifest: own


def _config_hash(cfg: RetargetConfig) -> str:
    return hashlib.sha256(cfg.model_dump_json().encode()).hexdigest()[:16]


def _spec_fields(spec: dict[str, Any]) -> dict[str, Any]:
    """A robot spec as a retarget depends on it (the resolved joint list is derived)."""
    return {k: v for k, v in spec.items() if k != "actuated_joints"}


def _up_to_date(job: ClipJob) -> dict[str, Any] | None:
    if job.force or not job.out.is_file():
        return None
    try:
        info = read_clip_meta(job.out)
    except Exception:
        return None
    ins = info["meta"]["inputs"]
    same = (ins.get("bvh", {}).get("sha256") == sha256_file(job.bvh)
            and ins.get("robot_model", {}).get("sha256") == sha256_file(Path(job.robot.model_path))
            and _spec_fields(info.get("robot", {}).get("spec", {})) ==
            _spec_fields(job.robot.spec.model_dump(mode="json"))
            and info.get("config_hash") == _config_hash(job.config))
    return info["quality"] | {"skipped": True} if same else None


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
    inputs: dict[str, str | Path] = {"bvh": job.bvh, "robot_model": Path(robot.urdf_path)}
    if job.binding:
        inputs["binding"] = job.binding
    meta = {"meta": make_meta(job.config.model_dump(), inputs), "quality": quality,
            "config_hash": _config_hash(job.config), "binding": binding_to_dict(binding),
            "robot": robot_record(robot), "fps": job.config.fps, "quaternion_order": "wxyz"}
    write_clip(job.out, df, meta)
    png = job.out.with_suffix(".png") if job.config.filmstrip else None
    if png is not None:
        keys = [skel.index(k.source) for k in binding.key_joints]
        mask = np.zeros(len(skel.names), dtype=bool)
        for k in keys:
            mask[[k, *skel.ancestors(k)]] = True
        _filmstrip(out, skel.parents, mask, robot, png, f"{job.bvh.name} -> {robot.config.name}")
    return quality | {"output": str(job.out), "png": str(png) if png else None}


def _robot_points(robot: RobotModel, out) -> tuple[np.ndarray, list[int]]:
    """Drawn robot skeleton: base, every joint, and the feet (sole, then toe, under each
    ankle) so the drawing stands on the ground instead of hovering at ankle height."""
    feet = robot.config.feet
    soles = [feet.left.sole, feet.right.sole] if feet else []
    toes = [robot.config.roles.get(k) for k in ("l_toe", "r_toe")] if soles else []
    extra = soles + [t for t in toes if t]
    tree = tree_from_robot(robot, frames=extra)
    _, jp = fk_joints(tree, out.q, out.root_rot, out.root_pos_m)
    _, fp = fk_frames(tree, out.q, out.root_rot, out.root_pos_m)
    n = 1 + len(tree.joint_names)
    parents = [-1] + [int(p) + 1 for p in tree.parents]
    parents += [int(j) + 1 for j in tree.frame_joint[:len(soles)]]  # soles hang on their joint
    parents += [n + k for k, t in enumerate(toes) if t]  # toes on their sole
    return np.concatenate([out.root_pos_m[:, None], jp, fp], axis=1), parents


def _filmstrip(out, src_parents, src_mask, robot: RobotModel, png: Path, title: str) -> None:
    rob, parents = _robot_points(robot, out)
    frames = [int(i) for i in np.linspace(0, len(out.q) - 1, 6)]
    fwd = out.root_rot[:, :2, 0].mean(axis=0)  # mean heading of the robot's root x axis
    heading = fwd / max(float(np.linalg.norm(fwd)), 1e-9)
    fig = filmstrip_figure(out.targets.src_pos_world_m, src_parents, rob, parents, out.t_s,
                           frames, title, heading, src_mask=src_mask)
    save_fig(fig, png, dpi=90)


def retarget_stand(robot_ref: ResolvedRobot, out: Path, cfg: RetargetConfig,
                   duration_s: float) -> dict[str, Any]:
    """Write the synthesised stand clip (the robot spec's stand_q held still)."""
    robot = load_model(robot_ref)
    rc = robot.config
    keys = [f for role, f in rc.roles.items() if f != rc.base_link]
    effs = list(rc.end_effectors.values())
    tree = tree_from_robot(robot, keys + effs)
    soles = [rc.end_effectors[n] for n in cfg.feet]
    clip = standstill(tree, robot.stand_q(), soles, sole_corners(robot), duration_s, cfg.fps)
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
                              {"robot_model": Path(robot.urdf_path)}),
            "quality": quality, "config_hash": _config_hash(cfg), "fps": cfg.fps,
            "robot": robot_record(robot), "quaternion_order": "wxyz"}
    write_clip(out, df, meta)
    return quality | {"output": str(out)}


def load_manifest(path: Path | None = None) -> dict[str, Any]:
    """The clip manifest (labels, label probabilities): the bundled one, or a YAML file."""
    if path is None:
        return package_yaml(MANIFEST)
    if not path.is_file():
        raise ConfigError(f"--manifest: {path} not found")
    man = read_yaml_file(path, "clip manifest")
    if not isinstance(man, dict) or not {"labels", "probabilities"} <= set(man):
        raise ConfigError(f"{path}: a clip manifest needs 'labels' and 'probabilities'")
    labels, probs = man["labels"], man["probabilities"]
    if not isinstance(labels, dict) or not all(isinstance(v, str) for v in labels.values()):
        raise InputFileError(path, "field 'labels': expected a mapping clip name -> label")
    if not isinstance(probs, dict):
        raise InputFileError(path, "field 'probabilities': expected a mapping label -> p")
    for k, v in probs.items():
        if isinstance(v, bool) or not isinstance(v, int | float) or not v >= 0:
            raise InputFileError(path, f"field 'probabilities.{k}': {v!r} is not a number >= 0")
    return man


class NoMotionClipError(HmimicError):
    """The clips kept for an index include no motion (only the stand clip, or none)."""


def present_label_probabilities(manifest_p: dict[str, float], clips: list[dict[str, Any]]
                                ) -> tuple[dict[str, float], list[str]]:
    """The manifest's label probabilities renormalised over the labels that have clips, and the
    labels dropped for having none; an index without a motion clip is an error."""
    present = {c["label"] for c in clips}
    if not present - {"stand"}:
        kept = ", ".join(sorted(present)) or "none"
        raise NoMotionClipError(f"no dataset index written: it would hold no motion clip "
                                f"(labels kept: {kept}); flagged clips are left out unless "
                                "--keep-flagged")
    dropped = sorted(k for k, v in manifest_p.items() if v > 0 and k not in present)
    p = {k: v for k, v in manifest_p.items() if k in present and v > 0}
    total = sum(p.values())
    if total <= 0:
        raise HmimicError("retarget: no label of the clips kept has a probability in the "
                          f"manifest (labels: {', '.join(sorted(present))})")
    return {k: v / total for k, v in p.items()}, dropped


def write_index(out_dir: Path, reports: list[dict[str, Any]], keep_flagged: bool,
                cfg: RetargetConfig | None = None, manifest: Path | None = None,
                robot: RobotModel | None = None) -> Path:
    man = load_manifest(manifest)
    clips = []
    for r in reports:
        stem = Path(r["clip"]).stem
        if r.get("flagged") and not keep_flagged:
            continue
        label = "stand" if r.get("synthesised") else man["labels"].get(stem, "unlabelled")
        clips.append({"clip": Path(r["output"]).name, "label": label,  # relative to the index
                      "speed_range_m_s": r.get("speed_range_m_s"), "frames": r["frames"],
                      "flagged": r.get("flagged", False)})
    probs, dropped = present_label_probabilities(man["probabilities"], clips)
    inputs: dict[str, str | Path] = {"manifest": manifest} if manifest else {}
    inputs |= {Path(r["output"]).stem: Path(r["output"]) for r in reports}
    config = (cfg.model_dump() if cfg else {}) | {"keep_flagged": keep_flagged,
                                                  "manifest": man}
    index = {"schema": {"name": "hmimic.dataset_index", "version": 2},  # v2: robot
             "meta": make_meta(config, inputs), "clips": clips,
             "label_probabilities": probs, "dropped_labels": dropped}
    if robot is not None:
        index["robot"] = robot_record(robot)
    path = out_dir / "index.json"
    write_json(path, index)
    return path


def _robot_of_bindings(bindings: list[Path] | None,
                       robot_ref: ResolvedRobot | None) -> ResolvedRobot:
    """The robot: the bindings' recorded one (a differing --robot is an error), else --robot."""
    recorded = None
    for b in bindings or []:
        r = robot_from_record(load_binding(b)[1]["robot"].get("record"), str(b))
        if recorded is not None and r is not None and not recorded.same_robot(r.spec):
            raise ConfigError(f"{b}: binds to robot {r.spec.name!r}, another binding to "
                              f"{recorded.spec.name!r}")
        recorded = recorded or r
    if recorded is not None and robot_ref is None:
        return recorded
    return robot_for_input(robot_ref, recorded, str(bindings[0]) if bindings else "--robot")


@locked_output("out_dir", "retarget")
def run_retarget(clips: list[Path], robot_ref: ResolvedRobot | None, out_dir: Path,
                 cfg: RetargetConfig, bindings: list[Path] | None = None, jobs: int = 1,
                 force: bool = False, keep_flagged: bool = False,
                 progress: Callable[[dict[str, Any]], None] | None = None,
                 stand_seconds: float = 0.0, manifest: Path | None = None
                 ) -> tuple[list[dict[str, Any]], Path | None]:
    if bindings and len(bindings) not in (1, len(clips)):
        raise ConfigError(f"--binding: give one file or one per clip ({len(clips)}), "
                          f"got {len(bindings)}")
    load_manifest(manifest)  # a bad manifest fails now, not after the clips
    robot = _robot_of_bindings(bindings, robot_ref)
    if not clips and stand_seconds <= 0:
        raise HmimicError("retarget: no clips given")
    todo = [ClipJob(c, robot, out_dir / f"{c.stem}.parquet",
                    (bindings[i] if len(bindings) > 1 else bindings[0]) if bindings else None,
                    cfg, force) for i, c in enumerate(clips)]
    for job in todo:  # every input checked before the first output is written
        if _up_to_date(job) is None:
            check_clip(job)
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
        reports.append(retarget_stand(robot, out_dir / "stand.parquet", cfg, stand_seconds))
    try:
        return reports, write_index(out_dir, reports, keep_flagged, cfg, manifest,
                                    load_model(robot))
    except NoMotionClipError:  # the clips are written; an index of them would mislead
        (out_dir / "index.json").unlink(missing_ok=True)
        return reports, None
