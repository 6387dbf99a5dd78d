"""Straightened reference clips: a walk along a circle comes back as a walk along a line with
the same base-frame motion; on a real retargeted walk, the simulator's kinematics put the feet
where the straightened clip says, and only the angular-velocity features change."""

from __future__ import annotations

import numpy as np

from hmimic.sim.reference import ClipArrays, clip_style_features
from hmimic.sim.spaces import quat_rotate, quat_rotate_inverse
from hmimic.sim.straighten import mean_yaw_rate, straighten_clip
from hmimic.skeleton.rotations import base_yaw, quat_mul
from tests.sim.poses import sole_error_m

ANG_VEL_COLS = [4, 5, 6]  # the base angular velocity in the 78-d style feature


def _circle_walk(speed_m_s: float = 1.0, radius_m: float = 3.0, pitch_rad: float = 0.1,
                 fps: float = 50.0, seconds: float = 3.0) -> ClipArrays:
    """A base walking forward along a circle (heading along the path), pitched forward, with
    feet at fixed base-frame offsets and arbitrary joints."""
    t = np.arange(int(seconds * fps)) / fps
    w = speed_m_s / radius_m
    psi = w * t + 0.4
    centre = np.array([1.0, -2.0])
    pos = np.stack([centre[0] + radius_m * np.sin(psi), centre[1] - radius_m * np.cos(psi),
                    np.full_like(t, 0.95)], axis=1)
    yaw = np.stack([np.cos(psi / 2), 0 * t, 0 * t, np.sin(psi / 2)], axis=1)
    pitch = np.array([np.cos(pitch_rad / 2), 0.0, np.sin(pitch_rad / 2), 0.0])
    quat = quat_mul(yaw, np.broadcast_to(pitch, yaw.shape))
    vel = np.stack([speed_m_s * np.cos(psi), speed_m_s * np.sin(psi), 0 * t], axis=1)
    ang = np.tile([0.0, 0.0, w], (len(t), 1))
    feet_base = np.array([[0.05, 0.1, -0.9], [-0.05, -0.1, -0.9]])
    feet = pos[:, None] + np.stack([quat_rotate(quat, np.broadcast_to(f, pos.shape))
                                    for f in feet_base], axis=1)
    rng = np.random.default_rng(0)
    q = rng.normal(size=(len(t), 31)) * 0.1
    return ClipArrays("circle", "walk", fps, pos, quat, vel, ang, q, np.gradient(q, axis=0) * fps,
                      feet)


def test_a_circle_becomes_a_line_with_the_same_base_frame_motion():
    c = _circle_walk()
    assert np.isclose(mean_yaw_rate(c), 1.0 / 3.0)
    s = straighten_clip(c)
    assert abs(mean_yaw_rate(s)) < 1e-12
    np.testing.assert_allclose(base_yaw(s.root_quat_wxyz), 0.4, atol=1e-12)
    # the path: a straight line along the first heading, at the walking speed (a chord per
    # frame of the circle, hence the tolerance)
    d = s.root_pos_m[:, :2] - s.root_pos_m[0, :2]
    along = d @ np.array([np.cos(0.4), np.sin(0.4)])
    across = d @ np.array([-np.sin(0.4), np.cos(0.4)])
    assert np.abs(across).max() < 1e-3
    np.testing.assert_allclose(along, np.arange(len(along)) / c.fps, rtol=1e-4, atol=1e-9)
    # its velocity is the rebuilt path's derivative (central differences)
    fd = np.gradient(s.root_pos_m, axis=0) * c.fps
    np.testing.assert_allclose(fd[1:-1], s.root_lin_vel_world[1:-1], atol=1e-3)
    np.testing.assert_allclose(s.root_ang_vel_world, 0.0, atol=1e-12)
    fa, fb = clip_style_features(c), clip_style_features(s)
    other = [k for k in range(fa.shape[1]) if k not in ANG_VEL_COLS]
    np.testing.assert_allclose(fa[:, other], fb[:, other], atol=1e-9)
    np.testing.assert_allclose(fb[:, ANG_VEL_COLS], 0.0, atol=1e-12)


def test_a_straight_clip_comes_back_as_it_was():
    c = _circle_walk(radius_m=1e12)
    s = straighten_clip(c, yaw_rate_rad_s=0.0)
    for f in ("root_pos_m", "root_quat_wxyz", "root_lin_vel_world", "root_ang_vel_world",
              "feet_pos_world_m", "q", "dq"):
        np.testing.assert_allclose(getattr(s, f), getattr(c, f), atol=1e-12)


def test_straightened_walk_in_the_simulator(sim_model, retargeted):
    from hmimic.sim.env_config import ReferenceConfig
    from hmimic.stages._sim import load_reference

    _, model = sim_model
    plain = load_reference(retargeted, ReferenceConfig())
    straight = load_reference(retargeted, ReferenceConfig(straighten=True))
    k = next(i for i, c in enumerate(plain.clips) if "walk" in c.name)
    clip, s = plain.clips[k], straight.clips[k]
    assert abs(mean_yaw_rate(clip)) > np.radians(2.0)  # the CMU walk turns about 6 deg/s
    assert abs(mean_yaw_rate(s)) < 1e-9 and s.name == clip.name
    fa, fb = plain.features[k], straight.features[k]
    other = [j for j in range(fa.shape[1]) if j not in ANG_VEL_COLS]
    np.testing.assert_allclose(fa[:, other], fb[:, other], atol=1e-9)
    w = mean_yaw_rate(clip)
    yaw_in_base = quat_rotate_inverse(s.root_quat_wxyz, np.tile([0.0, 0.0, w], (len(s.q), 1)))
    np.testing.assert_allclose(fa[:, ANG_VEL_COLS] - fb[:, ANG_VEL_COLS], yaw_in_base,
                               atol=1e-9)
    # the soles sit where the straightened states put them, as closely as in the original clip
    assert sole_error_m(model, s) < sole_error_m(model, clip) + 1e-6
