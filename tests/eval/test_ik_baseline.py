"""The mink baseline of `hmimic bench retarget` runs on the same targets and model."""

import pytest

from hmimic.stages._robot import resolve_robot
from hmimic.stages.bench import bench_retarget


def test_bench_retarget_compares_with_mink(data_dir, urdf):
    pytest.importorskip("mink")
    res = bench_retarget(data_dir / "mocap/cmu_136_10_crouch_walk.bvh", resolve_robot(urdf))
    for name in ("hmimic", "mink"):
        r = res[name]
        assert r["frames_per_s"] > 0
        assert r["joint_limit_violations"] == 0
        assert r["joint_vel_limit_violations"] == 0
    assert res["hmimic"]["key_joint_err_mean_m"] <= res["mink"]["key_joint_err_mean_m"] + 0.005


def test_mink_model_of_an_mjcf_robot_matches_pinocchio(data_dir):
    """G1's fixed-base MuJoCo model (free joint removed, base at the origin) puts every key
    point mink tracks where hmimic's pinocchio kinematics does, in the base frame."""
    import mujoco
    import numpy as np

    from hmimic.eval.ik_baseline import _frame, mujoco_fixed_base_mjcf
    from hmimic.sim.config import SimConfig
    from hmimic.stages._robot import resolve_robot
    from hmimic.stages._sim import load_sim

    g1 = resolve_robot("g1", data_dir)
    robot, _, _ = load_sim(g1, SimConfig())
    m = mujoco_fixed_base_mjcf(g1.model_path, robot.config)
    assert m.nq == robot.num_actuated  # no free joint left
    d = mujoco.MjData(m)
    q = np.random.default_rng(3).uniform(robot.q_lower, robot.q_upper)
    for name, v in zip(robot.actuated_joints, q, strict=True):
        d.qpos[m.joint(name).qposadr[0]] = v
    mujoco.mj_kinematics(m, d)
    names = [n for n in robot.config.roles.values() if n != robot.config.base_link]
    _, pos = robot.frame_poses(q, names, np.zeros(3), np.array([1.0, 0, 0, 0]))
    for k, n in enumerate(names):
        frame, kind = _frame(m, n)
        got = d.site(frame).xpos if kind == "site" else d.body(frame).xpos
        np.testing.assert_allclose(got, pos[k], atol=1e-6, err_msg=n)
