"""The MuJoCo Warp backend against C MuJoCo (`make test-warp`, on Warp's CPU device here: the
same kernels as on a GPU, slowly; needs the optional extra .[gpu]):
- JAXON and G1 stand under PD from the stand pose on both backends: joint positions within
  1e-3 rad after 0.1 s and 2e-2 rad after 0.5 s (Warp runs in float32), both soles in contact;
  and JAXON with every environment's physics randomised, the same bounds;
- the sensors of one mid-stride state of the walker (what observations, style features and
  reward terms read): kinematics within 1e-5, contact forces within 1e-4 of their size;
- the walker (models/jaxon-walk) for 10 s over 8 environments: the same survival, mean speed
  within 5 %;
- the device path: torch views aliasing the worlds' arrays, terms on them, `step_device`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco_warp")

from hmimic.sim.config import SimConfig  # noqa: E402
from hmimic.sim.env import VecEnv  # noqa: E402
from hmimic.sim.env_config import EnvConfig  # noqa: E402
from hmimic.stages._robot import resolve_robot  # noqa: E402
from hmimic.stages._sim import load_sim  # noqa: E402

N = 2
ROOT = Path(__file__).resolve().parents[1]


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


def _randomised(backend: str, steps: int) -> list[np.ndarray]:
    """JAXON under PD from the stand pose, every environment its own randomised physics
    (friction, contact damping, joint friction, masses, inertias, armature, gains, motor
    strength: the training randomisation, drawn from the same seed on both backends)."""
    robot, model, _ = load_sim(resolve_robot("jaxon"), SimConfig())
    cfg = EnvConfig(num_envs=N, nthread=0, backend=backend, device="cpu",
                    reference_init_prob=0.0,
                    randomization={"enabled": True, "per_episode": True, "pushes": False})
    env = VecEnv(model, cfg, robot.stand_q(), None, seed=3)
    env.reset()
    assert not np.allclose(env.models[0].body_mass, env.models[1].body_mass)
    target = np.tile(robot.stand_q(), (N, 1))
    qs = []
    for _ in range(steps):
        env.step(target)
        qs.append(env.qpos[:, 7:].copy())
    return qs


def test_randomised_models_agree_with_c_mujoco():
    """Per-environment randomised model fields on Warp (batched per world) against C MuJoCo
    stepping the same randomised models: within 1e-3 rad after 0.1 s, 2e-2 after 0.5 s; and the
    two environments' physics differ on both."""
    c, w = _randomised("mujoco", 25), _randomised("warp", 25)
    assert np.abs(w[4] - c[4]).max() < 1e-3
    assert np.abs(w[24] - c[24]).max() < 2e-2
    assert np.abs(c[24][0] - c[24][1]).max() > 1e-3  # the randomisation shows


def test_randomised_fields_are_uploaded_only_when_they_change():
    """The Warp backend uploads the per-world fields at start-up and after the physics event
    redraws them (episode ends), not at every step."""
    robot, model, _ = load_sim(resolve_robot("jaxon"), SimConfig())
    cfg = EnvConfig(num_envs=N, nthread=0, backend="warp", device="cpu",
                    reference_init_prob=0.0,
                    randomization={"enabled": True, "per_episode": True, "pushes": False})
    env = VecEnv(model, cfg, robot.stand_q(), None, seed=3)
    env.reset()
    uploads = []
    real = env.backend._upload_models
    env.backend._upload_models = lambda models: (uploads.append(1), real(models))
    target = np.tile(robot.stand_q(), (N, 1))
    for _ in range(5):
        env.step(target)
    assert len(uploads) == 1
    mass = env.models[0].body_mass.copy()
    env.steps[0] = env.max_steps - 1  # environment 0 times out at the next step
    env.step(target)
    env.step(target)
    assert len(uploads) == 2 and not np.allclose(env.models[0].body_mass, mass)


def test_sensors_agree_with_c_mujoco_given_the_same_state(data_dir):
    """What the observation, the style features and the reward terms read (the sensors), from
    one mid-stride state of the walker on both backends' forward kinematics."""
    import mujoco
    import mujoco_warp as mjw
    import warp as wp

    from hmimic.eval.rollout import constant, record
    from hmimic.stages._policy import evaluation_env, load_policy

    tp = load_policy(ROOT / "models/jaxon-walk")
    env = evaluation_env(tp, 1, 0, randomization={"enabled": False})
    record(env, tp.act, constant((0.8, 0.0, 0.0), 1), 60)  # 1.2 s into a walk
    m, d = env.model, mujoco.MjData(env.model)
    mujoco.mj_setState(m, d, env.state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    mujoco.mj_forward(m, d)
    with wp.ScopedDevice("cpu"):
        dw = mjw.put_data(m, d, nworld=1, nconmax=64, njmax=4 * 64 + 2 * m.nv)
        mjw.forward(mjw.put_model(m), dw)
        sens = dw.sensordata.numpy()[0]
    contact = np.zeros(m.nsensordata, dtype=bool)  # the contact sensors' counts and forces
    for i in np.flatnonzero(m.sensor_type == mujoco.mjtSensor.mjSENS_CONTACT):
        contact[m.sensor_adr[i]:m.sensor_adr[i] + m.sensor_dim[i]] = True
    # kinematics (what the observation and style features read) to float32's 1e-5; contact
    # forces from Warp's float32 solver to 1e-4 of their size (10 N: 0.4 mN)
    np.testing.assert_allclose(sens[~contact], d.sensordata[~contact], atol=1e-5, rtol=0)
    np.testing.assert_allclose(sens[contact], d.sensordata[contact], rtol=1e-4, atol=1e-6)


def test_the_walker_walks_alike_on_both_backends(data_dir):
    """models/jaxon-walk for 10 s at 0.8 m/s over 8 environments (nominal physics): the same
    survival and the mean forward speed within 5 %."""
    from hmimic.eval.rollout import constant, record
    from hmimic.sim.backend import make_backend
    from hmimic.stages._policy import evaluation_env, load_policy

    tp = load_policy(ROOT / "models/jaxon-walk")
    out = {}
    for backend in ("mujoco", "warp"):
        env = evaluation_env(tp, 8, 0, randomization={"enabled": False})
        env.backend = make_backend(backend, env.model, env.n, env.cfg.sim.substeps, 0)
        rec = record(env, tp.act, constant((0.8, 0.0, 0.0), 8), 500)
        alive = rec.base_pos_m[-1, :, 2] > 0.6
        speed = (rec.base_pos_m[-1, :, 0] - rec.base_pos_m[250, :, 0]) / 5.0
        out[backend] = alive, float(speed[alive].mean()) if alive.any() else 0.0
    assert (out["warp"][0] == out["mujoco"][0]).all()
    assert abs(out["warp"][1] - out["mujoco"][1]) <= 0.05 * abs(out["mujoco"][1])


def test_bench_sim_measures_the_warp_backend_beside_c_mujoco():
    """`hmimic bench sim --backend warp`: the env on Warp, bare Warp stepping and C MuJoCo on
    every core, all positive and the env no faster than its own bare backend allows."""
    from hmimic.stages.bench import bench_sim

    r = bench_sim(resolve_robot("jaxon"), 4, 1.0, rounds=1, backend="warp", device="cpu")
    assert r["backend"] == "warp" and r["raw_nominal_threads"] >= 1
    assert min(r["env_steps_per_s"], r["raw_backend_steps_per_s"],
               r["raw_policy_steps_per_s"]) > 0
    assert r["ratio_backend"] < 1.5


def test_torch_views_share_the_device_state_and_the_terms_run_on_them():
    """`torch_views` alias the worlds' arrays (no copy); the array-API terms run on them and
    give the host path's values (to float32); `step_device` from the ctrl view steps as the
    host path does."""
    import torch

    from hmimic.sim.spaces import projected_gravity

    robot, model, _ = load_sim(resolve_robot("jaxon"), SimConfig())
    cfg = EnvConfig(num_envs=N, nthread=0, backend="warp", device="cpu",
                    reference_init_prob=0.0)
    host, dev = (VecEnv(model, cfg, robot.stand_q(), None, seed=0) for _ in range(2))
    host.reset(), dev.reset()
    target = np.tile(robot.stand_q(), (N, 1))
    host.step(target), dev.step(target)
    views = dev.backend.torch_views()
    assert views["qpos"].data_ptr() == dev.backend.d.qpos.ptr  # the same memory
    assert isinstance(views["qpos"], torch.Tensor) and views["qpos"].shape == (N, model.nq)
    np.testing.assert_array_equal(views["qpos"].double().numpy(), dev.qpos)
    g = projected_gravity(views["qpos"][:, 3:7])  # a term on the device's tensors
    assert isinstance(g, torch.Tensor)
    np.testing.assert_allclose(g.double().numpy(), projected_gravity(dev.qpos[:, 3:7]),
                               atol=1e-6)
    host.step(target)  # the host path: state and controls copied in, results copied out
    views["ctrl"].copy_(torch.from_numpy(target.astype(np.float32)))
    dev.backend.step_device()  # nothing crosses to the host
    np.testing.assert_allclose(views["qpos"].double().numpy(), host.qpos, atol=1e-6)
    np.testing.assert_allclose(views["sensordata"].double().numpy(), host.sensordata,
                               rtol=1e-5, atol=1e-5)
