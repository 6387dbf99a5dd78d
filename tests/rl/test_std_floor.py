"""min_action_std: a floor on the actor's action std held after every update (off by default:
the std is learned freely)."""

from __future__ import annotations

import numpy as np


def _runner(retargeted, **fields):
    from hmimic.sim.env_config import EnvConfig
    from hmimic.stages._sim import build_runner
    from tests.rl.params import flat_config

    cfg = flat_config(steps_per_env=4, actor_hidden=(8,), critic_hidden=(8,),
                      motion_critic_hidden=(8,), critic_batch=8, init_std=0.05,
                      env=EnvConfig(num_envs=2, nthread=0), compile=False, **fields)
    return build_runner(cfg, None, retargeted)


def test_the_floor_lifts_the_std_and_holds_it(retargeted):
    run = _runner(retargeted, min_action_std=0.3)
    run.train_iteration()
    std = run.alg.ac.log_std.exp().detach().numpy()
    assert std.min() >= 0.3 - 1e-6 and np.allclose(std, 0.3, atol=1e-6)  # all lifted to it


def test_without_a_floor_the_std_is_left_to_the_update(retargeted):
    run = _runner(retargeted)
    run.train_iteration()
    assert run.alg.ac.log_std.exp().detach().numpy().max() < 0.1
