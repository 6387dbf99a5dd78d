"""The push curriculum (sim.randomization.Pushes with push_curriculum): each environment's kick
level moves by hand-computable steps, settles where the target share of kicks is survived, is
off (the old stream of kicks) by default, travels with the env state, and the evaluation envs
never use it."""

from __future__ import annotations

import numpy as np
import pytest

from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig, RandomizationConfig
from hmimic.sim.randomization import Pushes

DT = 0.02
CUR = RandomizationConfig(pushes=True, push_interval_s=(0.1, 0.1), push_velocity_m_s=1.0,
                          push_curriculum=True, push_curriculum_start_m_s=0.2,
                          push_curriculum_step_m_s=0.02, push_curriculum_target=0.75)


def _kick_all(p: Pushes, rng: np.random.Generator, n: int) -> np.ndarray:
    got: list[np.ndarray] = []
    p.apply(rng, np.ceil(p.next_step).astype(int), lambda ids, dv: got.append(dv))
    return got[0]


def test_levels_move_by_hand_computed_steps():
    rng = np.random.default_rng(0)
    p = Pushes(CUR, DT, 4)
    p.schedule(rng, np.arange(4))
    assert p.level_m_s == pytest.approx([0.2] * 4) and not p.kicked.any()
    dv = _kick_all(p, rng, 4)  # first kicks: nothing survived yet, levels unchanged
    assert p.level_m_s == pytest.approx([0.2] * 4) and (np.abs(dv) <= 0.2).all()
    _kick_all(p, rng, 4)  # every environment survived its first kick
    assert p.level_m_s == pytest.approx([0.22] * 4)
    p.schedule(rng, np.array([3]))  # environment 3 restarts: no kick yet in its episode
    p.end_episodes(np.array([0]), np.array([1, 3]))  # 0 fell, 1 timed out after a kick
    # a fall: -0.02 x 0.75 / 0.25 = -0.06; a time-out after a kick +0.02; without one: 0
    assert p.level_m_s == pytest.approx([0.16, 0.24, 0.22, 0.22])
    for _ in range(10):
        p.end_episodes(np.array([0]), np.array([], dtype=np.intp))
    assert p.level_m_s[0] == 0.0  # clipped at no kick
    p.level_m_s[2] = 0.99
    _kick_all(p, rng, 4)
    assert p.level_m_s[2] == 1.0  # and at push_velocity_m_s


def test_level_settles_where_the_target_share_of_kicks_is_survived():
    """A robot that survives a kick of level L with probability 1 - L: the target 0.75 puts
    the levels at 0.25 on average."""
    rng, fate = np.random.default_rng(1), np.random.default_rng(2)
    n = 256
    p = Pushes(CUR, DT, n)
    p.schedule(rng, np.arange(n))
    levels = []
    for k in range(600):
        survive = fate.random(n) < 1.0 - p.level_m_s  # the level of the kick about to come
        _kick_all(p, rng, n)
        fell = np.flatnonzero(~survive)
        p.end_episodes(fell, np.array([], dtype=np.intp))
        p.schedule(rng, fell)
        if k >= 300:
            levels.append(p.level_m_s.mean())
    assert np.mean(levels) == pytest.approx(0.25, abs=0.02)


def test_without_the_curriculum_the_kicks_are_the_old_uniform_draws():
    rc = RandomizationConfig(pushes=True, push_interval_s=(0.1, 0.1), push_velocity_m_s=0.5)
    p = Pushes(rc, DT, 3)
    rng = np.random.default_rng(5)
    p.schedule(rng, np.arange(3))
    dv = _kick_all(p, rng, 3)
    ref = np.random.default_rng(5)
    ref.uniform(0.1, 0.1, size=3)  # the schedule's draw
    assert np.array_equal(dv, ref.uniform(-0.5, 0.5, size=(3, 2)))
    p.end_episodes(np.arange(3), np.array([], dtype=np.intp))
    assert p.level_m_s == pytest.approx([0.5] * 3)  # levels unused and unchanged


def test_levels_travel_with_the_env_state_and_evaluation_turns_them_off(sim_model):
    robot, m = sim_model
    rc = CUR.model_copy(update={"enabled": False})
    cfg = EnvConfig(num_envs=4, nthread=0, randomization=rc)
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=3)
    env.reset()
    for _ in range(15):  # kicks every 0.1 s: levels rise after the second
        env.step(np.tile(robot.stand_q(), (4, 1)))
    assert (env.pushes.level_m_s > 0.2).all()
    s = env.get_state()
    other = VecEnv(m, cfg, robot.stand_q(), None, seed=4)
    other.set_full_state(s)
    assert np.array_equal(other.pushes.level_m_s, env.pushes.level_m_s)
    assert np.array_equal(other.pushes.kicked, env.pushes.kicked)


class _Built(Exception):
    """Raised by the stand-in make_env, carrying the config the evaluation env was given."""


def test_evaluation_envs_use_the_standard_fixed_kicks(monkeypatch):
    from hmimic.eval.protocols import STANDARD_PUSHES
    from hmimic.stages import _policy

    def make_env(cfg, *args, **kwargs):
        raise _Built(cfg)

    monkeypatch.setattr(_policy, "make_env", make_env)

    class Tp:  # the fields evaluation_env reads
        cfg = type("C", (), {"env": EnvConfig(randomization=CUR)})()
        robot = model = None

    with pytest.raises(_Built) as built:
        _policy.evaluation_env(Tp(), 4, 0, randomization=STANDARD_PUSHES)  # type: ignore[arg-type]
    rc = built.value.args[0].randomization
    assert not rc.push_curriculum and rc.push_velocity_m_s == 0.5 and rc.pushes


def test_a_start_above_the_max_is_a_config_error():
    with pytest.raises(ValueError, match="push_curriculum_start_m_s 0.6 is above"):
        RandomizationConfig(push_curriculum=True, push_curriculum_start_m_s=0.6)
    RandomizationConfig(push_curriculum_start_m_s=0.6)  # unused without the curriculum
