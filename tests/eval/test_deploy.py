"""The standalone deploy runner against the training env, and terrain contacts."""

import json
import re

import mujoco
import numpy as np
import pytest

from hmimic.deploy import runner as D
from hmimic.sim.config import SimConfig
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig, RandomizationConfig
from hmimic.stages._policy import load_policy
from hmimic.stages._robot import resolve_robot
from hmimic.stages._sim import load_sim
from hmimic.stages.export import export_run

COMMITTED = "models/jaxon-stand"


@pytest.fixture(scope="module")
def exported(urdf, tmp_path_factory):
    from pathlib import Path

    run = Path(__file__).resolve().parents[2] / COMMITTED
    out = tmp_path_factory.mktemp("export") / "policy"
    export_run(run, resolve_robot(urdf), out)
    return run, out


def test_deploy_agrees_with_the_env_for_50_steps(exported, urdf):
    run, out = exported
    layout = json.loads(out.with_suffix(".json").read_text())
    assert layout["initial_state"]["stand_q_rad"] and layout["physics"]["substeps"] == 4
    assert layout["lineage"]["trained_at_commit"] and layout["lineage"]["iteration"] > 0
    paths = [m.group(1) for m in
             re.finditer(r'"path": "([^"]*)"', out.with_suffix(".json").read_text())]
    assert paths and not [p for p in paths if p.startswith("/")]  # no absolute machine paths
    tp = load_policy(run, resolve_robot(urdf))
    cfg, robot, model, xml = tp.cfg, tp.robot, tp.model, tp.xml
    onnx = D.OnnxPolicy(str(out.with_suffix(".onnx")))
    cmd = np.array([0.5, 0.0, 0.0])
    ours = D.trace(onnx, xml, layout, cmd, 50)
    ecfg = cfg.env.model_copy(update={"num_envs": 1, "reference_init_prob": 0.0,
                                      "randomization": RandomizationConfig()})
    env = VecEnv(model, ecfg, robot.stand_q(), None, 0)
    env.reset()
    theirs = []
    for _ in range(50):
        env.command[:] = cmd
        o = env.observe()
        theirs.append(o[0])
        env.step(onnx(o))
    theirs = np.stack(theirs)
    np.testing.assert_allclose(ours, theirs, atol=1e-6)
    assert np.ptp(theirs[:, 9:40], axis=0).max() > 1e-3  # and the joints did move


def test_latency_and_setups_run(exported, urdf):
    _, out = exported
    layout = json.loads(out.with_suffix(".json").read_text())
    _, _, xml = load_sim(resolve_robot(urdf), SimConfig())
    onnx = D.OnnxPolicy(str(out.with_suffix(".onnx")))
    r = D.run_episodes(onnx, xml, layout, D.Setup("1 ms", timestep_s=0.001),
                       np.zeros((1, 3)), 1.0)
    assert r["substeps"] == 20 and r["survival"] == 1.0


def test_a_non_foot_contact_on_a_step_ends_the_episode(urdf):
    """A robot lying on the stairs' landing, 0.3 m above the floor, touches no floor geom but
    the landing: the terrain-aware sensor sees it and the episode ends."""
    def lying_env(terrain):
        robot, model, _ = load_sim(resolve_robot(urdf), SimConfig(), terrain=terrain,
                                   stair_height_m=0.05)
        cfg = EnvConfig(num_envs=1, nthread=0, min_base_height_m=0.0)
        env = VecEnv(model, cfg, robot.stand_q(), None, 0)
        env.reset()
        qpos = env.qpos.copy()
        qpos[0, :3] = [3.1, 0.0, 0.3 + 0.15]  # above the landing (2.8 - 3.4 m, top 0.3 m)
        qpos[0, 3:7] = [np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0]  # lying on its front
        env.set_state(np.array([0]), qpos, np.zeros_like(env.qvel))
        return env, robot
    env, robot = lying_env("stairs")
    assert env.base_height()[0] == pytest.approx(0.15)  # above the ground under it
    res = env.step(env.qpos[:, 7:].copy())
    flat, _ = lying_env("flat")
    res_flat = flat.step(flat.qpos[:, 7:].copy())
    assert res.done[0] and not res.timeout[0] and res.terms["termination"][0] == 1.0
    assert not res_flat.done[0]


def test_terrain_height_under_the_stairs(urdf):
    from hmimic.sim.terrain import stairs_layout, terrain_boxes, terrain_height

    _, model, _ = load_sim(resolve_robot(urdf), SimConfig(), terrain="stairs", stair_height_m=0.05)
    boxes = terrain_boxes(model)
    lay = stairs_layout(step_height_m=0.05)
    xs = np.array([[0.5, 0], [1.15, 0], [1.45, 0], [3.0, 0], [4.0, 0], [lay["end_x_m"] + 1, 0]])
    np.testing.assert_allclose(terrain_height(boxes, xs), [0, 0.05, 0.1, 0.3, 0.2, 0])
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "terrain") > 0
