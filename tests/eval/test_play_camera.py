"""`hmimic play`'s camera (issue 40: it opened on one shin and the robot walked out of view):
the tracking camera of hmimic.viz.video.follow_base frames the whole robot, in the stand pose
and 5 m further along, clear of the image border (MuJoCo's segmentation render: which geom each
pixel shows)."""

from __future__ import annotations

import mujoco
import numpy as np


def _robot_box(model, data, cam, h=480, w=640):
    r = mujoco.Renderer(model, h, w)
    r.enable_segmentation_rendering()
    r.update_scene(data, cam)
    seg = r.render()[..., 0]  # object id per pixel, -1 background
    r.close()
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    ys, xs = np.nonzero((seg >= 0) & (seg != floor))
    return ys.min(), ys.max(), xs.min(), xs.max(), len(ys) / (h * w)


def test_the_follow_camera_frames_the_whole_robot(sim_model) -> None:
    from hmimic.sim.model import stand_qpos
    from hmimic.viz.video import follow_base

    robot, model = sim_model
    data = mujoco.MjData(model)
    cam = mujoco.MjvCamera()
    follow_base(cam, model)
    for x in (0.0, 5.0):
        data.qpos[:] = stand_qpos(model, robot.stand_q())
        data.qpos[0] += x
        mujoco.mj_forward(model, data)
        y0, y1, x0, x1, share = _robot_box(model, data, cam)
        assert y0 > 10 and y1 < 470 and x0 > 10 and x1 < 630, (x, y0, y1, x0, x1)
        assert share > 0.02  # the robot fills part of the view (as in the videos), not a speck
