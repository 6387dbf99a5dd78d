"""Stage `play`: a trained policy live in MuJoCo's viewer, steered from the keyboard.

Keys (GLFW codes): up / down arrow change the forward speed by 0.1 m/s, left / right the yaw
rate by 0.1 rad/s, space stops. The overlay shows the command and the measured base speed in
the heading frame and yaw rate (from the simulated state, not from the policy)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from hmimic.errors import HmimicError
from hmimic.robot.spec import ResolvedRobot
from hmimic.sim.spaces import quat_rotate
from hmimic.stages._policy import evaluation_env, load_policy
from hmimic.viz.video import follow_base

KEY_UP, KEY_DOWN, KEY_LEFT, KEY_RIGHT, KEY_SPACE = 265, 264, 263, 262, 32


@dataclass
class Steering:
    """The command the keys set: (vx [m/s], vy, yaw rate [rad/s]), within the given bounds."""

    vx_range: tuple[float, float] = (-0.5, 1.5)
    yaw_range: tuple[float, float] = (-1.0, 1.0)
    command: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def key(self, code: int) -> None:
        step = {KEY_UP: (0, 0.1), KEY_DOWN: (0, -0.1), KEY_LEFT: (2, 0.1), KEY_RIGHT: (2, -0.1)}
        if code == KEY_SPACE:
            self.command[:] = 0.0
        elif code in step:
            i, d = step[code]
            lo, hi = self.vx_range if i == 0 else self.yaw_range
            self.command[i] = float(np.clip(round(self.command[i] + d, 2), lo, hi))


def measured_speed(qpos: np.ndarray, qvel: np.ndarray) -> tuple[float, float]:
    """Forward speed in the heading frame [m/s] and yaw rate [rad/s] of the base."""
    quat = qpos[None, 3:7]
    fwd = quat_rotate(quat, np.array([[1.0, 0.0, 0.0]]))[0]
    heading = np.array([fwd[0], fwd[1], 0.0]) / max(np.hypot(fwd[0], fwd[1]), 1e-9)
    yaw_rate = float(quat_rotate(quat, qvel[None, 3:6])[0, 2])  # qvel[3:6] is local
    return float(heading @ qvel[:3]), yaw_rate


def play_loop(step: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]], steering: Steering,
              viewer: Any, dt_s: float, max_steps: int | None = None,
              realtime: bool = True) -> int:
    """Run until the viewer closes (or `max_steps`): step(command) -> (qpos, qvel) of the
    simulated robot, shown in `viewer` (a mujoco.viewer.Handle or a stand-in)."""
    n = 0
    while viewer.is_running() and (max_steps is None or n < max_steps):
        t0 = time.perf_counter()
        qpos, qvel = step(steering.command.copy())
        with viewer.lock():
            viewer.d.qpos[:], viewer.d.qvel[:] = qpos, qvel
            mujoco.mj_forward(viewer.m, viewer.d)
        v, w = measured_speed(qpos, qvel)
        c = steering.command
        viewer.set_texts((None, mujoco.mjtGridPos.mjGRID_TOPLEFT,
                          "command vx / yaw\nmeasured vx / yaw\nkeys",
                          f"{c[0]:+.2f} m/s  {c[2]:+.2f} rad/s\n{v:+.2f} m/s  {w:+.2f} rad/s\n"
                          "arrows: speed, turn; space: stop"))
        viewer.sync()
        n += 1
        if realtime:
            time.sleep(max(0.0, dt_s - (time.perf_counter() - t0)))
    return n


def run_play(run: Path, robot: ResolvedRobot | None, seed: int = 0) -> int:
    """Open the viewer on the run's policy (one nominal environment, pushes off)."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise HmimicError("play needs a display (no DISPLAY or WAYLAND_DISPLAY); without one, "
                          "record a video: hmimic evaluate RUN --video, or hmimic replay CLIP "
                          "--video")
    import mujoco.viewer

    tp = load_policy(run, robot)
    env = evaluation_env(tp, 1, seed)
    obs = env.reset()
    state = {"obs": obs}

    def step(command: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        env.command[0] = command
        res = env.step(tp.act(state["obs"]))
        state["obs"] = res.obs
        return env.qpos[0].copy(), env.qvel[0].copy()

    steering = Steering()
    data = mujoco.MjData(tp.model)
    with mujoco.viewer.launch_passive(tp.model, data, key_callback=steering.key) as viewer:
        with viewer.lock():
            follow_base(viewer.cam, tp.model)  # the whole robot in view, as in the videos
        return play_loop(step, steering, viewer, env.dt)

