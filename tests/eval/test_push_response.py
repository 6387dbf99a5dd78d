"""Recovery steps after a kick, read from the sole force sensors: hand-made force traces."""

from __future__ import annotations

import numpy as np
import pytest

from hmimic.eval.protocols import SOLE_LOADED_N, push_response

DT = 0.02


def _forces(steps: int, n: int) -> np.ndarray:
    return np.full((steps, n, 2), 400.0)  # both soles loaded throughout


def test_steps_delay_and_fall_are_counted_from_the_kick():
    f = _forces(100, 5)
    push = 20
    f[30:45, 1, 0] = 0.0  # env 1: left foot lifted 10 steps after the kick for 0.3 s
    f[50:60, 1, 1] = 0.0  # ... then the right foot: 2 steps
    f[25:26, 2, 0] = 0.0  # env 2: one unloaded frame (0.02 s) is not a step
    f[10:25, 3, 0] = 0.0  # env 3: a swing begun before the kick is not a recovery step
    f[70:, 4, 0] = 0.0    # env 4: toppling unloads a sole and never sets it down: no step
    fell_at = np.array([-1, -1, -1, -1, 85])
    r = push_response(f, fell_at, push, DT)
    assert list(r["steps"]) == [0, 2, 0, 0, 0]
    assert r["first_step_s"][1] == pytest.approx(10 * DT)
    assert np.isnan(r["first_step_s"][[0, 2, 3, 4]]).all()
    assert np.isnan(r["fall_after_s"][:4]).all()
    assert r["fall_after_s"][4] == pytest.approx(65 * DT)


def test_a_step_before_the_fall_counts_and_one_after_it_does_not():
    f = _forces(100, 1)
    f[40:50, 0, 0] = 0.0   # a step, then a fall at 60
    f[65:75, 0, 1] = 0.0   # after the fall: not the first episode
    r = push_response(f, np.array([60]), 30, DT)
    assert r["steps"][0] == 1 and r["first_step_s"][0] == pytest.approx(10 * DT)


def test_counted_steps_lift_the_sole_in_the_physics(data_dir):
    """The committed walker, standing, kicked forward: the first step counted from the force
    sensors is a sole that rose above the ground (its world position, an independent reading);
    the unkicked robot takes none. (Measured: after 0.6-0.8 m/s it makes one short step within
    0.3 s and topples about 1.1 s later; after 1.0 m/s it runs the push out.)"""
    from pathlib import Path

    from hmimic.eval.gait import yaw_of
    from hmimic.eval.rollout import constant, record
    from hmimic.stages.evaluate import Context

    ctx = Context(Path(__file__).resolve().parents[2] / "models/jaxon-walk", None, 12345)
    mag = np.array([0.0, 0.6, 1.0])
    env = ctx.env(len(mag))
    push = int(round(1.0 / env.dt))

    def kick(e, t):
        if t == push:
            a = yaw_of(e.qpos[:, 3:7])
            e.kick(np.arange(e.n), np.stack([mag * np.cos(a), mag * np.sin(a)], 1))

    rec = record(env, ctx.act, constant((0.0, 0.0, 0.0), env.n), push + int(2.5 / env.dt),
                 (kick,))
    r = push_response(rec.sole_force_z_n, rec.fell_at, push, rec.dt_s)
    assert r["steps"][0] == 0 and np.isnan(r["fall_after_s"][0])
    assert (r["steps"][1:] >= 1).all()
    for i in (1, 2):
        lift = rec.sole_pos_world_m[:, i, :, 2] - rec.ground_under_soles_m[:, i]
        unloaded = rec.sole_force_z_n[:, i] <= SOLE_LOADED_N
        first = push + int(round(r["first_step_s"][i] / rec.dt_s))
        foot = int(np.argmax(unloaded[first]))
        down = np.flatnonzero(~unloaded[first:, foot])[0] + first
        assert lift[first:down, foot].max() > 0.01  # the sole left the floor by > 1 cm
