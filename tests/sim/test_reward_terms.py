"""The reward's named terms: one registry in summation order, one loop, weights by name; a new
term is one function and one config line."""

from __future__ import annotations

import numpy as np
import pytest

from hmimic.cli._common import parse_overrides
from hmimic.errors import ConfigError
from hmimic.rl.config import TrainConfig
from hmimic.sim import reward_terms as T
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import RewardConfig
from hmimic.sim.rewards import compose
from hmimic.stages._config import resolve

#: The order the hand-written weights table summed in before the registry (and the names
#: the metrics log), which the registry must keep: a resumed run continues bit for bit.
ORDER = ["vel_lin", "vel_yaw", "style", "action_rate", "action_jerk", "torque", "joint_acc",
         "termination", "feet_air_time", "feet_slip", "capture", "gait_contact", "swing_height"]


def test_the_registry_keeps_the_summation_order_and_the_weights():
    w = RewardConfig(velocity=0.7, joint_acceleration=-1e-7, feet_slip=-0.1)
    table = T.reward_weights(w, with_style=True)
    assert list(table) == ORDER
    assert table["vel_lin"] == table["vel_yaw"] == 0.7 and table["joint_acc"] == -1e-7
    assert table["feet_slip"] == -0.1 and table["style"] == 0.5
    assert list(T.reward_weights(w, with_style=False)) == [k for k in ORDER if k != "style"]


@pytest.fixture
def base_height_term():
    """A new term registered the documented way, removed again after the test."""
    @T.reward_term("base_height")
    def base_height(env, sig):
        return (env.base_height() - 1.0) ** 2
    yield base_height
    del T.REWARD_TERMS["base_height"]


def test_a_new_term_is_one_function_and_one_config_line(sim_model, base_height_term):
    robot, m = sim_model
    cfg = resolve(TrainConfig, sets=parse_overrides(["env.rewards.base_height=-0.5",
                                                     "env.num_envs=2", "env.nthread=0"])).env
    assert T.reward_weights(cfg.rewards, with_style=False)["base_height"] == -0.5
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    res = env.step(np.tile(robot.stand_q(), (2, 1)))
    expected_term = (env.base_height() - 1.0) ** 2  # nothing reset: no env was done
    assert not res.done.any()
    np.testing.assert_array_equal(res.terms["base_height"], expected_term)
    # the env's reward is the weighted sum in the registry's order, the new term last
    by_hand = np.zeros(2)
    for k, w in T.reward_weights(cfg.rewards, with_style=False).items():
        by_hand = by_hand + w * res.terms[k]
    np.testing.assert_array_equal(res.reward, by_hand)
    assert res.reward[0] == pytest.approx(
        compose({k: v for k, v in res.terms.items() if k != "base_height"},
                T.reward_weights(RewardConfig(), with_style=False))[0]
        - 0.5 * expected_term[0], rel=1e-12)


def test_a_weight_that_names_no_term_is_refused_with_the_field():
    with pytest.raises(ConfigError, match=r"env\.rewards.*'upright' names no reward term.*"
                                          r"feet_slip"):
        resolve(TrainConfig, sets=parse_overrides(["env.rewards.upright=0.2"]))


def test_a_weight_of_a_term_without_a_field_must_be_a_number(base_height_term):
    with pytest.raises(ValueError, match="must be a number"):
        RewardConfig(base_height="high")
    assert RewardConfig(base_height=-1).model_dump()["base_height"] == -1
