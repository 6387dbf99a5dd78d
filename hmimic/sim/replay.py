"""Play a retargeted clip in the sim model: kinematically, or tracked by the PD controller
(base free, or held on the clip's root trajectory), reporting the tracking error."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class TrackingReport:
    frames: int
    joint_err_mean_rad: float
    joint_err_max_rad: float
    root_pos_err_final_m: float
    min_base_height_m: float
    finite: bool

    def as_dict(self) -> dict[str, float | int | bool]:
        return self.__dict__.copy()


def play_kinematic(model: mujoco.MjModel, qpos: Array,
                   on_frame: Callable[[mujoco.MjData], None] | None = None) -> None:
    d = mujoco.MjData(model)
    for qp in qpos:
        d.qpos[:] = qp
        mujoco.mj_forward(model, d)
        if on_frame:
            on_frame(d)


def track(model: mujoco.MjModel, qpos: Array, qvel: Array, fps: float, hold_base: bool,
          on_frame: Callable[[mujoco.MjData], None] | None = None) -> TrackingReport:
    """PD-track the clip's joint positions; qpos (T, nq), qvel (T, nv) at `fps`."""
    d = mujoco.MjData(model)
    d.qpos[:], d.qvel[:] = qpos[0], qvel[0]
    mujoco.mj_forward(model, d)
    substeps = max(1, int(round(1.0 / (fps * model.opt.timestep))))
    err, zmin, finite = [], np.inf, True
    for t in range(1, len(qpos)):
        d.ctrl[:] = qpos[t, 7:]
        for k in range(substeps):
            if hold_base:  # the base follows the clip, interpolated within the frame
                a = (k + 1) / substeps
                d.qpos[:3] = (1 - a) * qpos[t - 1, :3] + a * qpos[t, :3]
                d.qpos[3:7] = qpos[t, 3:7]
                d.qvel[:6] = qvel[t, :6]
            mujoco.mj_step(model, d)
        if not np.all(np.isfinite(d.qpos)):
            finite = False
            break
        err.append(np.abs(d.qpos[7:] - qpos[t, 7:]))
        zmin = min(zmin, float(d.qpos[2]))
        if on_frame:
            on_frame(d)
    e = np.array(err) if err else np.full((1, model.nu), np.nan)
    return TrackingReport(len(err), float(e.mean()), float(e.max()),
                          float(np.linalg.norm(d.qpos[:3] - qpos[len(err), :3])), zmin, finite)


def replayed_style_features(env, qpos: Array, qvel: Array) -> Array:
    """(T, style) the env's own style features of clip states put into the simulator one per
    environment (kinematic: set, forward, read the sensors); `env` needs num_envs >= T."""
    ids = np.arange(len(qpos))
    env.set_state(ids, qpos, qvel)
    return env.style()[: len(qpos)]


def feature_mismatch(dataset: Array, replayed: Array,
                     groups: dict[str, slice]) -> dict[str, dict[str, float]]:
    """Per feature group: max and mean |dataset - replayed| over frames and features."""
    diff = np.abs(dataset - replayed)
    return {name: {"max": float(diff[:, sl].max()), "mean": float(diff[:, sl].mean())}
            for name, sl in groups.items()}
