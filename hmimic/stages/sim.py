"""Stages `replay` and `robot export`: write the MuJoCo model, replay clips in it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from hmimic.errors import HmimicError, InputFileError
from hmimic.io.artifacts import atomic_path
from hmimic.io.clip_artifact import joint_columns, read_clip
from hmimic.robot.spec import ResolvedRobot
from hmimic.sim.config import SimConfig
from hmimic.sim.reference import clip_mujoco_state
from hmimic.sim.replay import play_kinematic, track
from hmimic.stages._robot import robot_for_input, robot_from_record
from hmimic.stages._sim import clip_arrays, load_sim, sole_names, write_video

Robot = ResolvedRobot | None  # an explicit --robot, or None: the input's


def export_mjcf(robot: ResolvedRobot, out: Path, sim: SimConfig) -> Path:
    _, _, xml = load_sim(robot, sim)
    with atomic_path(out) as tmp:
        tmp.write_text(xml)
    return out


def replay(clip: Path, robot_ref: Robot, sim: SimConfig, physics: bool, hold_base: bool,
           video: Path | None = None, fps_video: int = 30) -> dict[str, Any]:
    df, info = read_clip(clip)
    chosen = robot_for_input(robot_ref, robot_from_record(info.get("robot"), str(clip)),
                             str(clip))
    robot, model, _ = load_sim(chosen, sim)
    c = clip_arrays(clip, soles=sole_names(chosen.spec))
    if list(joint_columns(df)) != list(robot.actuated_joints):
        raise InputFileError(clip, "the clip's joints are not this robot's actuated joints")
    qpos, qvel = clip_mujoco_state(c)
    frames: list[np.ndarray] = []
    grab = _video_grabber(model, frames, c.fps, fps_video) if video else None
    if physics:
        rep: dict[str, Any] = track(model, qpos, qvel, c.fps, hold_base, grab).as_dict()
        rep["fall_height_m"] = robot.config.termination_height_m
        rep["fell"] = bool(rep["min_base_height_m"] < robot.config.termination_height_m)
    else:
        play_kinematic(model, qpos, grab)
        rep = {"frames": len(qpos)}
    if video:
        write_video(video, frames, fps_video)
        rep["video"] = str(video)
    return rep | {"clip": clip.name, "physics": physics, "hold_base": hold_base}


def _video_grabber(model: mujoco.MjModel, frames: list, fps_clip: float, fps_video: int):
    try:
        renderer = mujoco.Renderer(model, 360, 480)
    except Exception as e:  # noqa: BLE001 (no GL context: EGL/OSMesa missing)
        raise HmimicError(f"rendering unavailable ({e}); set MUJOCO_GL=egl or osmesa "
                          "(Debian: libegl1 or libosmesa6)") from None
    cam = mujoco.MjvCamera()
    cam.type, cam.distance, cam.elevation, cam.azimuth = mujoco.mjtCamera.mjCAMERA_TRACKING, \
        3.5, -15.0, 90.0
    cam.trackbodyid = 1
    every = max(1, int(round(fps_clip / fps_video)))
    count = [0]

    def grab(d: mujoco.MjData) -> None:
        if count[0] % every == 0:
            renderer.update_scene(d, cam)
            frames.append(renderer.render().copy())
        count[0] += 1
    return grab
