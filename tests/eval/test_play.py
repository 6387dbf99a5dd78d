"""`hmimic play`: keyboard steering, the viewer loop (a stand-in viewer; the real one needs a
display) driving the committed policy, and the clear error where no display exists."""

from __future__ import annotations

import contextlib
from pathlib import Path

import mujoco
import numpy as np
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.stages._policy import evaluation_env, load_policy
from hmimic.stages.play import (
    KEY_DOWN,
    KEY_LEFT,
    KEY_SPACE,
    KEY_UP,
    Steering,
    measured_speed,
    play_loop,
)

RUN = Path(__file__).resolve().parents[2] / "models/jaxon-stand"


class FakeViewer:
    def __init__(self, model: mujoco.MjModel, on_sync=None):
        self.m, self.d = model, mujoco.MjData(model)
        self.texts, self.syncs, self.on_sync = None, 0, on_sync

    def is_running(self) -> bool:
        return True

    def lock(self):
        return contextlib.nullcontext()

    def set_texts(self, texts) -> None:
        self.texts = texts

    def sync(self) -> None:
        self.syncs += 1
        if self.on_sync:
            self.on_sync(self.syncs)


def test_keys_steer_within_bounds():
    s = Steering()
    for _ in range(30):
        s.key(KEY_UP)
    assert s.command[0] == 1.5  # capped
    s.key(KEY_DOWN)
    s.key(KEY_LEFT)
    np.testing.assert_allclose(s.command, [1.4, 0.0, 0.1])
    s.key(KEY_SPACE)
    assert not s.command.any()


def test_measured_speed_is_in_the_heading_frame():
    yaw = np.pi / 2  # facing +y, moving +y at 0.8 m/s, turning at 0.3 rad/s (local z)
    qpos = np.r_[0, 0, 1, np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]
    v, w = measured_speed(qpos, np.r_[0, 0.8, 0, 0, 0, 0.3])
    assert abs(v - 0.8) < 1e-9 and abs(w - 0.3) < 1e-9


def test_the_loop_drives_the_policy_and_shows_the_measured_speed(data_dir):
    tp = load_policy(RUN)
    env = evaluation_env(tp, 1, 0)
    state = {"obs": env.reset()}

    def step(command):
        env.command[0] = command
        state["obs"] = env.step(tp.act(state["obs"])).obs
        return env.qpos[0].copy(), env.qvel[0].copy()

    steering = Steering()
    viewer = FakeViewer(tp.model, lambda n: steering.key(KEY_UP) if n <= 5 else None)
    n = play_loop(step, steering, viewer, env.dt, max_steps=150, realtime=False)
    assert n == 150 == viewer.syncs
    np.testing.assert_allclose(steering.command, [0.5, 0, 0])
    np.testing.assert_allclose(viewer.d.qpos, env.qpos[0])  # the viewer shows the sim state
    assert "+0.50 m/s" in viewer.texts[3]
    v, _ = measured_speed(env.qpos[0], env.qvel[0])
    assert f"{v:+.2f} m/s" in viewer.texts[3].splitlines()[1]
    assert env.qpos[0, 2] > 0.7  # still up after 3 s


def test_play_without_a_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    res = CliRunner().invoke(app, ["play", str(RUN)])
    assert res.exit_code == 2 and "play needs a display" in res.output
    assert "Traceback" not in res.output
