"""Rendered gait frames beside the reference: touchdown alignment, frame timing, and an env for
a run trained with reference-drawn commands (the protocols set commands themselves)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hmimic.eval.gait import ContactRule
from hmimic.viz.gait_frames import first_left_touchdown, frame_indices, render_poses

PILOT = Path(__file__).resolve().parents[2] / "models/jaxon-walk"


def _soles(T: int, swing: tuple[int, int], dt: float) -> np.ndarray:
    """Right foot planted; left foot lifted 10 cm and moved forward during `swing`."""
    s = np.zeros((T, 2, 3))
    s[:, 1, 1] = -0.2
    a, b = swing
    s[a:b, 0, 2] = 0.10
    s[a:b, 0, 0] = np.linspace(0.0, 0.4, b - a)
    s[b:, 0, 0] = 0.4
    return s


def test_first_left_touchdown_is_the_end_of_the_first_swing():
    dt = 0.02
    assert first_left_touchdown(_soles(100, (30, 50), dt), dt, ContactRule()) == 50
    assert first_left_touchdown(np.zeros((40, 2, 3)), dt, ContactRule()) == 0  # never lifts


def test_frame_indices_are_spaced_in_seconds_and_clipped():
    idx = frame_indices(100, 0.02, 10, 5, 0.15)
    assert idx.tolist() == [10, 18, 25, 32, 40]  # 0.15 s = 7.5 frames, rounded
    assert frame_indices(20, 0.02, 10, 4, 0.2).tolist() == [10, 19, 19, 19]


def test_render_poses_gives_distinct_images(sim_model):
    _, model = sim_model
    q0 = model.qpos0.copy()
    q0[2] = 1.0
    q1 = q0.copy()
    q1[0] += 0.5
    q1[7:] += 0.3  # every joint moved: the silhouette changes
    try:
        imgs = render_poses(model, np.stack([q0, q1]), size=(120, 100))
    except Exception as e:  # noqa: BLE001
        pytest.skip(f"no offscreen GL here: {e}")
    assert imgs[0].shape == (120, 100, 3)
    assert imgs[0].std() > 1.0  # not a blank image
    assert np.abs(imgs[0].astype(int) - imgs[1].astype(int)).mean() > 0.5


def test_evaluation_env_of_a_run_with_reference_commands():
    from hmimic.stages._policy import evaluation_env, load_policy

    tp = load_policy(PILOT)
    assert tp.cfg.env.commands.mode == "reference"
    env = evaluation_env(tp, 2, 0)
    env.reset()
    env.command[:] = [0.5, 0.0, 0.0]
    for _ in range(5):
        env.step(tp.act(env.observe()))
    assert np.allclose(env.command, [0.5, 0.0, 0.0])  # held: the protocol owns the command
