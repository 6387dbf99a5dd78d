"""The evaluation's heading hold (a joystick's heading mode): the correction's sign, cap and
wrap on a stand-in env, and in the physics on the committed walker that drifts open loop."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from hmimic.eval.rollout import heading_hold

ROOT = Path(__file__).resolve().parents[2]


def _yaw_quat(psi):
    psi = np.asarray(psi, dtype=float)
    return np.stack([np.cos(psi / 2), 0 * psi, 0 * psi, np.sin(psi / 2)], axis=1)


def _fake_env(psi, yaw_cmd):
    qpos = np.zeros((len(psi), 8))
    qpos[:, 3:7] = _yaw_quat(psi)
    command = np.zeros((len(psi), 3))
    command[:, 2] = yaw_cmd
    return SimpleNamespace(qpos=qpos, command=command, dt=0.02)


def test_correction_sign_cap_and_wrap():
    hook = heading_hold(2.0, max_rate_rad_s=0.5)
    env = _fake_env([0.3, 1.0, 3.1], 0.0)
    hook(env, 0)
    np.testing.assert_allclose(env.command[:, 2], 0.0, atol=1e-12)  # on target at step 0
    env = _fake_env([0.2, 2.0, -3.1], 0.0)
    hook(env, 1)
    # 2 x 0.1 rad behind: turn left; 1 rad past: capped; across +-pi: the short way round
    np.testing.assert_allclose(env.command[:, 2], [0.2, -0.5, 2.0 * (6.2 - 2 * np.pi)],
                               atol=1e-9)


def test_the_target_follows_the_scheduled_yaw_rate():
    """A robot that turns exactly as commanded gets no correction."""
    hook = heading_hold(1.0)
    psi = 0.0
    for t in range(200):
        env = _fake_env([psi], 0.3)
        hook(env, t)
        assert abs(env.command[0, 2] - 0.3) < 1e-9
        psi = float(np.angle(np.exp(1j * (psi + 0.3 * env.dt))))


def test_heading_hold_stops_the_committed_walkers_drift(data_dir):
    """models/jaxon-walk drifts about -1.7 deg/s at 1 m/s open loop (seed 12345); with the
    heading closed at the command level its heading stays put."""
    from hmimic.eval.gait import base_yaw
    from hmimic.eval.rollout import ramp, record
    from hmimic.stages.evaluate import Context

    ctx = Context(ROOT / "models/jaxon-walk", None, 12345)
    rates, cmds = [], []
    for hooks in ((), (heading_hold(1.0),)):
        env = ctx.env(1)
        steps = int(round(12.0 / env.dt))
        rec = record(env, ctx.act, ramp(1.0, 0.5, 1), steps, hooks)
        assert rec.alive[-1, 0]
        last = slice(steps - int(round(6.0 / env.dt)), steps)
        yaw = base_yaw(rec.base_quat_wxyz[last, 0])
        rates.append(np.degrees(np.polyfit(np.arange(len(yaw)) * env.dt, yaw, 1)[0]))
        cmds.append(rec.command[last, 0, 2])
    print(f"yaw rate over the last 6 s, open loop / held: {rates[0]:+.2f} / {rates[1]:+.2f} deg/s")
    assert abs(rates[0]) > 1.0, rates  # open loop it turns
    assert abs(rates[1]) < min(0.5, abs(rates[0]) / 3), rates  # held, it does not
    assert np.abs(cmds[0]).max() == 0.0 and 0 < np.abs(cmds[1]).max() <= 0.5


def test_evaluation_runs_the_policy_on_one_thread():
    """The policy's small batches run on one thread, which cannot contend with the physics."""
    import torch

    from hmimic.stages.evaluate import Context

    before = torch.get_num_threads()
    try:
        torch.set_num_threads(2)
        Context(ROOT / "models/jaxon-walk", None, 0)
        assert torch.get_num_threads() == 1
    finally:
        torch.set_num_threads(before)
