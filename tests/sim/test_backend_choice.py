"""The physics backend is chosen by name; MuJoCo Warp without its optional extra is a one-line
configuration error (`make test` runs without the extra)."""

from __future__ import annotations

import importlib.util

import pytest

from hmimic.errors import ConfigError
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig


@pytest.mark.skipif(importlib.util.find_spec("mujoco_warp") is not None,
                    reason="the extra is installed: tests_warp/ covers the backend")
def test_warp_without_the_extra_says_how_to_install_it(sim_model):
    robot, m = sim_model
    with pytest.raises(ConfigError, match=r"pip install -e '\.\[gpu\]'"):
        VecEnv(m, EnvConfig(num_envs=1, nthread=0, backend="warp"), robot.stand_q(), None)


def test_an_unknown_backend_is_refused_by_the_config():
    with pytest.raises(ValueError, match="backend"):
        EnvConfig(backend="mjx")
