"""Stage helpers for the simulator: build/export the MuJoCo model, load reference motions,
replay clips, benchmark the environment."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from hmimic.errors import HmimicError, InputFileError
from hmimic.io.artifacts import atomic_path
from hmimic.io.clip_artifact import as_array, joint_columns, read_clip
from hmimic.robot.config import load_robot_config
from hmimic.robot.model import RobotModel, load_robot, urdf_without_geometry
from hmimic.robot.vrml import read_vrml_model
from hmimic.sim.config import SimConfig
from hmimic.sim.env import STATE_SPEC, VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.model import build_model, build_spec, to_mjcf
from hmimic.sim.reference import ClipArrays, ReferenceMotions, clip_mujoco_state
from hmimic.sim.replay import play_kinematic, track
from hmimic.sim.terrain import add_rough, add_stairs
from hmimic.stages.common import robot_sibling


def load_sim(urdf: Path, sim: SimConfig, robot_config: str | None = None,
             terrain: str = "flat", stair_height_m: float = 0.05, seed: int = 0
             ) -> tuple[RobotModel, mujoco.MjModel, str]:
    """Robot description, compiled MuJoCo model and its MJCF text."""
    rcfg = load_robot_config(robot_config)
    robot = load_robot(rcfg, urdf)
    vrml_path = robot_sibling(urdf, rcfg.vrml)
    vrml = read_vrml_model(vrml_path) if vrml_path else None
    hulls = robot_sibling(urdf, rcfg.hull_dir)
    if terrain == "flat":
        model, xml = build_model(urdf_without_geometry(urdf), rcfg, sim, vrml, hulls)
        return robot, model, xml
    spec = build_spec(urdf_without_geometry(urdf), rcfg, sim, vrml, hulls)
    if terrain == "stairs":
        add_stairs(spec, step_height_m=stair_height_m)
    else:
        add_rough(spec, np.random.default_rng(seed))
    xml = to_mjcf(spec, rcfg)
    return robot, mujoco.MjModel.from_xml_string(xml), xml


def export_mjcf(urdf: Path, out: Path, sim: SimConfig) -> Path:
    _, _, xml = load_sim(urdf, sim)
    with atomic_path(out) as tmp:
        tmp.write_text(xml)
    return out


def clip_arrays(path: Path, label: str = "unlabelled") -> ClipArrays:
    df, info = read_clip(path)
    names = joint_columns(df)

    def cols(prefix: str, axes: list[str]) -> np.ndarray:
        return df[[f"{prefix}_{a}" for a in axes]].to_numpy()

    feet = [f for f in ("L_SOLE", "R_SOLE") if f"ee_{f}_x_m" in df.columns]
    if len(feet) != 2:
        raise InputFileError(path, "clip has no ee_L_SOLE / ee_R_SOLE columns")
    feet_pos = np.stack([df[[f"ee_{f}_{a}_m" for a in "xyz"]].to_numpy() for f in feet], axis=1)
    return ClipArrays(path.stem, label, float(info["fps"]),
                      df[[f"root_pos_{a}_m" for a in "xyz"]].to_numpy(),
                      df[[f"root_quat_{a}" for a in "wxyz"]].to_numpy(),
                      cols("root_lin_vel_world", ["x_m_s", "y_m_s", "z_m_s"]),
                      cols("root_ang_vel_world", ["x_rad_s", "y_rad_s", "z_rad_s"]),
                      as_array(df, "q_", "_rad", names), as_array(df, "dq_", "_rad_s", names),
                      feet_pos)


def load_reference(index_path: Path) -> ReferenceMotions:
    """All clips of a dataset index (retarget output) as reference motions."""
    if not index_path.is_file():
        raise InputFileError(index_path, "dataset index not found; run 'hmimic retarget'")
    index = json.loads(index_path.read_text())
    clips = [clip_arrays(index_path.parent / c["clip"], c["label"]) for c in index["clips"]]
    if not clips:
        raise HmimicError(f"{index_path}: the dataset index lists no clips")
    return ReferenceMotions(clips, index["label_probabilities"])


def replay(clip: Path, urdf: Path, sim: SimConfig, physics: bool, hold_base: bool,
           video: Path | None = None, fps_video: int = 30) -> dict[str, Any]:
    robot, model, _ = load_sim(urdf, sim)
    c = clip_arrays(clip)
    if list(joint_columns(read_clip(clip)[0])) != list(robot.actuated_joints):
        raise InputFileError(clip, "the clip's joints are not this robot's actuated joints")
    qpos, qvel = clip_mujoco_state(c)
    frames: list[np.ndarray] = []
    grab = _video_grabber(model, frames, c.fps, fps_video) if video else None
    if physics:
        rep: dict[str, Any] = track(model, qpos, qvel, c.fps, hold_base, grab).as_dict()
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


def write_video(path: Path, frames: list, fps: int) -> None:
    try:
        import imageio.v2 as imageio
    except ImportError:
        raise HmimicError("writing MP4 needs imageio[ffmpeg]: pip install 'hmimic[video]'") \
            from None
    with atomic_path(path, keep_suffix=True) as tmp:
        with imageio.get_writer(tmp, format="FFMPEG", fps=fps, codec="libx264",
                                macro_block_size=8) as w:
            for f in frames:
                w.append_data(f)  # type: ignore[attr-defined]


def bench_sim(urdf: Path, num_envs: int, seconds: float, nthread: int = 2) -> dict[str, Any]:
    """Env policy steps/s against raw rollout stepping of the same model and substeps."""
    cfg = EnvConfig(num_envs=num_envs, nthread=nthread)
    robot, model, _ = load_sim(urdf, cfg.sim)
    env = VecEnv(model, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    action = np.tile(robot.stand_q(), (num_envs, 1))
    env_rate = _rate(lambda: env.step(action), seconds) * num_envs
    from mujoco import rollout

    datas = [mujoco.MjData(model) for _ in range(max(nthread, 1))]
    state = env.state.copy()
    ctrl = np.tile(action[:, None, :], (1, cfg.sim.substeps, 1))
    out = np.zeros((num_envs, cfg.sim.substeps, state.shape[1]))
    sens = np.zeros((num_envs, cfg.sim.substeps, model.nsensordata))
    runner = rollout.Rollout(nthread=nthread)
    models = [model] * num_envs

    def raw() -> None:
        runner.rollout(models, datas, state, ctrl, nstep=cfg.sim.substeps, state=out,
                       sensordata=sens, skip_checks=True)
        state[:] = out[:, -1]
    raw_rate = _rate(raw, seconds) * num_envs
    return {"num_envs": num_envs, "nthread": nthread, "substeps": cfg.sim.substeps,
            "timestep_s": cfg.sim.timestep_s, "env_steps_per_s": env_rate,
            "raw_policy_steps_per_s": raw_rate, "ratio": env_rate / raw_rate,
            "state_size": int(mujoco.mj_stateSize(model, STATE_SPEC))}


def _rate(fn, seconds: float) -> float:
    for _ in range(5):
        fn()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        fn()
        n += 1
    return n / (time.perf_counter() - t0)
