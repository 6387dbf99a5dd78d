"""The MuJoCo Warp backend against C MuJoCo (`make test-warp`, on Warp's CPU device here: the
same kernels as on a GPU, slowly; needs the optional extra .[gpu]). JAXON and G1 stand under PD
from the stand pose on both backends: joint positions within 1e-3 rad after 0.1 s and 2e-2 rad
after 0.5 s (Warp runs in float32), both soles in contact on both."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco_warp")

from hmimic.errors import ConfigError  # noqa: E402
from hmimic.sim.config import SimConfig  # noqa: E402
from hmimic.sim.env import VecEnv  # noqa: E402
from hmimic.sim.env_config import EnvConfig  # noqa: E402
from hmimic.stages._robot import resolve_robot  # noqa: E402
from hmimic.stages._sim import load_sim  # noqa: E402

N = 2


def _stand(robot_name: str, backend: str, steps: int) -> tuple[list[np.ndarray], np.ndarray]:
    robot, model, _ = load_sim(resolve_robot(robot_name), SimConfig())
    cfg = EnvConfig(num_envs=N, nthread=0, backend=backend, device="cpu",
                    reference_init_prob=0.0)
    env = VecEnv(model, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    target = np.tile(robot.stand_q(), (N, 1))
    qs = []
    for _ in range(steps):
        env.step(target)
        qs.append(env.qpos[:, 7:].copy())
    soles = env.sensordata[:, [env.sens["l_sole_contact"].start, env.sens["r_sole_contact"].start]]
    return qs, soles


@pytest.mark.parametrize("robot_name", ["jaxon", "g1"])
def test_standing_under_pd_agrees_with_c_mujoco(robot_name, data_dir):
    c, c_soles = _stand(robot_name, "mujoco", 25)
    w, w_soles = _stand(robot_name, "warp", 25)
    assert np.abs(w[4] - c[4]).max() < 1e-3  # 0.1 s (5 policy steps of 20 ms)
    assert np.abs(w[24] - c[24]).max() < 2e-2  # 0.5 s
    assert (c_soles > 0).all() and (w_soles > 0).all()


def test_randomised_models_are_refused_with_the_setting_to_change(data_dir):
    robot, model, _ = load_sim(resolve_robot("jaxon"), SimConfig())
    cfg = EnvConfig(num_envs=N, nthread=0, backend="warp", randomization={"enabled": True})
    env = VecEnv(model, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    with pytest.raises(ConfigError, match="randomization.enabled false"):
        env.step(np.tile(robot.stand_q(), (N, 1)))
