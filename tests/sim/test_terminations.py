"""Falls by name: the listed conditions end an episode, each counted by name; the default list
is the fall rule of before (`fallen`)."""

from __future__ import annotations

import numpy as np
import pytest

from hmimic.errors import ConfigError
from hmimic.rl.config import TrainConfig
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.terminations import DEFAULT_TERMINATIONS, any_of, fallen, terminations
from hmimic.stages._config import resolve


def test_the_default_conditions_are_the_fall_rule():
    rng = np.random.default_rng(0)
    h, others = rng.uniform(0.2, 1.0, 200), rng.integers(0, 3, 200).astype(float)
    by = terminations(DEFAULT_TERMINATIONS, h, 0.5, others)
    np.testing.assert_array_equal(any_of(by, 200), fallen(h, 0.5, others))
    np.testing.assert_array_equal(by["base_height"], h < 0.5)
    np.testing.assert_array_equal(by["body_contact"], others > 0)


def test_a_robot_lying_down_ends_by_both_and_only_the_listed_count(sim_model):
    robot, m = sim_model
    low = EnvConfig(num_envs=2, nthread=0, min_base_height_m=2.0)  # every base is "low"
    env = VecEnv(m, low, robot.stand_q(), None, seed=0)
    env.reset()
    res = env.step(np.tile(robot.stand_q(), (2, 1)))
    assert res.done.all() and res.info["fell/base_height"] == 2
    assert res.info["fell/body_contact"] == 0 and res.info["fell"] == 2
    contact_only = EnvConfig(num_envs=2, nthread=0, min_base_height_m=2.0,
                             terminations=("body_contact",))
    env = VecEnv(m, contact_only, robot.stand_q(), None, seed=0)
    env.reset()
    res = env.step(np.tile(robot.stand_q(), (2, 1)))
    assert not res.done.any() and "fell/base_height" not in res.info


def test_an_unknown_condition_is_refused_with_the_field():
    with pytest.raises(ConfigError, match=r"env\.terminations.*unknown termination 'flip'"):
        resolve(TrainConfig, sets={"env": {"terminations": ["flip"]}})
