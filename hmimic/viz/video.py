"""Offscreen video of a recorded rollout: a camera beside the robot that follows its base and
frames the whole body, with a speed bar overlaid (white: command, green: measured)."""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.eval.gait import yaw_of

Array = NDArray[np.float64]


def _speed_bar(img: NDArray[np.uint8], command: float, measured: float, v_max: float) -> None:
    h, w = img.shape[:2]
    scale = (w - 40) / max(v_max, 1e-6)
    y0 = h - 28
    img[y0:y0 + 8, 20:20 + int(max(command, 0) * scale)] = 255
    img[y0 + 12:y0 + 20, 20:20 + int(np.clip(measured, 0, v_max) * scale)] = (40, 200, 60)
    for k in range(int(v_max) + 1):  # a tick every 1 m/s
        x = 20 + int(k * scale)
        img[y0 - 6:y0 + 22, x:x + 2] = 0


SIDE_VIEW = {"distance": 4.8, "elevation": -8.0}  # frames JAXON's whole body, feet to head


def follow_base(cam: mujoco.MjvCamera, model: mujoco.MjModel) -> None:
    """A camera that follows the floating base from the side at the videos' distance, so the
    whole robot stays in view as it walks (MuJoCo's tracking camera; the user can still turn
    and zoom it)."""
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = int(model.jnt_bodyid[0])  # the body of the free joint: the base
    cam.distance, cam.elevation = SIDE_VIEW["distance"], SIDE_VIEW["elevation"]
    cam.azimuth = 90.0  # looking along +y: the robot walks to the right


def render_frames(model: mujoco.MjModel, qpos: Array, command: Array, measured: Array,
                  every: int = 2, size: tuple[int, int] = (480, 640)) -> list[NDArray[np.uint8]]:
    """Frames of qpos (T, nq) every `every` steps; command and measured speed (T,) [m/s]."""
    renderer = mujoco.Renderer(model, *size)
    d = mujoco.MjData(model)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.elevation = SIDE_VIEW["distance"], SIDE_VIEW["elevation"]
    v_max = max(float(np.nanmax(command)) if len(command) else 1.0, 1.0)
    frames = []
    for t in range(0, len(qpos), every):
        d.qpos[:] = qpos[t]
        mujoco.mj_forward(model, d)
        yaw = np.degrees(yaw_of(qpos[t, 3:7]))
        cam.lookat[:] = [qpos[t, 0], qpos[t, 1], 0.85]
        cam.azimuth = yaw + 90.0  # side view, robot walking to the right
        renderer.update_scene(d, cam)
        img = renderer.render().copy()
        _speed_bar(img, float(command[t]), float(measured[t]), v_max)
        frames.append(img)
    renderer.close()
    return frames
