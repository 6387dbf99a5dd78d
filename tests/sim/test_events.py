"""The env's events as named terms (hmimic.sim.events): the default list is today's pushes and
randomised physics, a listed event's hooks run where the loop says, an unlisted one not at all,
and a new event is one function and one config line."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from hmimic.sim import events as E
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig, RandomizationConfig
from hmimic.stages._sim import load_reference

FAST_PUSHES = RandomizationConfig(enabled=True, pool_size=2, pushes=True,
                                  push_interval_s=(0.05, 0.1), push_velocity_m_s=0.5)


def _env(sim_model, retargeted, **kw):
    robot, m = sim_model
    cfg = EnvConfig(num_envs=3, nthread=0, randomization=FAST_PUSHES, **kw)
    return VecEnv(m, cfg, robot.stand_q(), load_reference(retargeted), seed=3)


def test_the_default_events_push_and_draw_physics(sim_model, retargeted):
    env = _env(sim_model, retargeted)
    assert env.cfg.events == ("push", "physics")
    env.reset()
    assert np.isfinite(env.pushes.next_step).all()  # scheduled at the reset
    for _ in range(10):
        env.step(env.action)
    assert np.abs(env.pushes.last_dv_world_m_s).sum() > 0  # kicked


def test_an_unlisted_event_does_not_run(sim_model, retargeted):
    env = _env(sim_model, retargeted, events=("physics",))
    env.reset()
    assert np.isinf(env.pushes.next_step).all()
    for _ in range(10):
        env.step(env.action)
    assert not np.abs(env.pushes.last_dv_world_m_s).any()


def test_a_new_event_is_one_function_and_one_config_line(sim_model, retargeted):
    calls: list[tuple[str, int]] = []

    @E.event_term("count", step=True, reset=True, startup=True)
    def count(env, hook, *args):
        calls.append((hook, len(args[0]) if args else env.n))

    try:
        env = _env(sim_model, retargeted, events=("push", "physics", "count"))
        assert calls == [("startup", 3)]
        env.reset()
        env.step(env.action)
        assert calls[1:] == [("reset", 3), ("step", 3)]
    finally:
        del E.EVENT_TERMS["count"]


def test_unknown_events_and_hooks_are_refused():
    with pytest.raises(ValidationError, match="unknown term 'kick'; valid: push, physics"):
        EnvConfig(events=("kick",))
    with pytest.raises(ValueError, match="unknown hook 'on_fall'"):
        E.event_term("x", on_fall=True)
    assert EnvConfig(events=()).events == ()


def test_a_new_command_mode_is_one_function_and_one_config_line(sim_model, retargeted):
    """Commands are named terms too (hmimic.sim.commands.COMMAND_TERMS, env.commands.mode)."""
    from hmimic.sim.commands import COMMAND_TERMS, command_term
    from hmimic.sim.env_config import CommandConfig

    @command_term("top_speed")
    def top_speed(sampler, rng, command, ids, hi):
        command[ids, 0] = hi

    try:
        cmd = CommandConfig(mode="top_speed", lin_vel_x=(0.0, 1.5), yaw_rate=(0.0, 0.0))
        env = _env(sim_model, retargeted, commands=cmd)
        env.reset()
        np.testing.assert_array_equal(env.command, [[1.5, 0.0, 0.0]] * 3)
    finally:
        del COMMAND_TERMS["top_speed"]
    with pytest.raises(ValidationError, match="unknown command mode 'top_speed'"):
        CommandConfig(mode="top_speed")
