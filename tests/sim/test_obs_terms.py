"""The observation and style-feature terms as named parts (hmimic.sim.obs_terms): the paper's
layouts by default, a new term is one function and one config line, listed terms are laid out
in config order, unknown names refused, the reflection read from the term."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from hmimic.sim import obs_terms as T
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.mirror import mirror_map, observation_mirror
from hmimic.stages._sim import load_reference


@pytest.fixture
def extra_terms():
    """Two terms registered for one test, as a user adds them, and removed after."""

    @T.observation_term("command_speed_m_s", lambda n: 1, mirror=(1.0,))
    def command_speed(s: T.PolicyState) -> np.ndarray:
        return np.linalg.norm(s.command[:, :2], axis=1, keepdims=True)

    @T.style_term("feet_z", lambda n: 2)
    def feet_z(s: T.KinematicState) -> np.ndarray:
        return s.feet_pos_base_m[:, [2, 5]]

    yield
    del T.OBSERVATION_TERMS["command_speed_m_s"], T.STYLE_TERMS["feet_z"]


def test_the_default_layouts_are_the_papers():
    assert T.policy_spec(31).size == 102 and T.style_spec(31).size == 78
    assert T.policy_spec(29).names == list(T.DEFAULT_OBSERVATIONS)
    assert T.policy_spec(31, 0.8).names[-1] == "gait_clock_sin_cos"
    assert EnvConfig().observations == T.DEFAULT_OBSERVATIONS
    assert EnvConfig().style_features == T.DEFAULT_STYLE_FEATURES


def test_a_new_observation_term_is_one_function_and_one_config_line(
        extra_terms, sim_model, retargeted):
    robot, m = sim_model
    ref = load_reference(retargeted)
    cfg = EnvConfig(num_envs=3, nthread=0,
                    observations=T.DEFAULT_OBSERVATIONS + ("command_speed_m_s",))
    env = VecEnv(m, cfg, robot.stand_q(), ref, seed=1)
    plain = VecEnv(m, EnvConfig(num_envs=3, nthread=0), robot.stand_q(), ref, seed=1)
    obs, base = env.reset(), plain.reset()
    assert obs.shape == (3, 103) and env.obs_spec.names[-1] == "command_speed_m_s"
    np.testing.assert_array_equal(obs[:, :102], base)  # the paper's layout stays a prefix
    np.testing.assert_allclose(obs[:, 102], np.linalg.norm(env.command[:, :2], axis=1))
    index, sign = observation_mirror(env.obs_spec, *mirror_map(m))
    assert index[102] == 102 and sign[102] == 1.0


def test_listed_order_is_the_layout(sim_model, retargeted):
    robot, m = sim_model
    ref = load_reference(retargeted)
    names = ("joint_pos_rad", "base_ang_vel_base_rad_s")
    env = VecEnv(m, EnvConfig(num_envs=2, nthread=0, observations=names), robot.stand_q(),
                 ref, seed=1)
    obs = env.reset()
    np.testing.assert_array_equal(obs[:, :env.nu], env.qpos[:, 7:])
    np.testing.assert_array_equal(obs[:, env.nu:], env.qvel[:, 3:6])


def test_a_new_style_term_reaches_the_robot_and_the_reference_alike(
        extra_terms, sim_model, retargeted):
    robot, m = sim_model
    names = T.DEFAULT_STYLE_FEATURES + ("feet_z",)
    ref = load_reference(retargeted, style_names=names)
    env = VecEnv(m, EnvConfig(num_envs=3, nthread=0, style_features=names), robot.stand_q(),
                 ref, seed=1)
    qpos, qvel = ref.states[0]
    frames = np.array([0, len(qpos) // 2, len(qpos) - 1])
    env.set_state(np.arange(3), qpos[frames], qvel[frames])
    style = env.style()
    assert style.shape == (3, 80) == (3, ref.features[0].shape[1])
    np.testing.assert_allclose(style, ref.features[0][frames], atol=1e-5)
    np.testing.assert_array_equal(style[:, -2:], style[:, [-6, -3]])  # the feet's z


def test_unknown_or_repeated_terms_are_refused():
    with pytest.raises(ValidationError, match="unknown term 'height_m'; valid: base_ang_vel"):
        EnvConfig(observations=("height_m",))
    with pytest.raises(ValidationError, match="each term once"):
        EnvConfig(style_features=("height", "height"))
    with pytest.raises(ValidationError, match="gait_clock_sin_cos needs gait.clock_period_s"):
        EnvConfig(observations=T.DEFAULT_OBSERVATIONS + ("gait_clock_sin_cos",))


def test_a_term_without_a_reflection_is_refused_by_the_symmetry_loss(sim_model):
    _, m = sim_model
    T.observation_term("unreflected", lambda n: 1)(lambda s: s.command[:, :1])
    try:
        spec = T.policy_spec(m.nu, names=("unreflected",))
        with pytest.raises(ValueError, match="unreflected: no known left-right reflection"):
            observation_mirror(spec, *mirror_map(m))
    finally:
        del T.OBSERVATION_TERMS["unreflected"]
