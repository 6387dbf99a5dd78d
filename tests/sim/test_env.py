"""The MuJoCo model and the vectorised environment."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hmimic.sim.config import SimConfig
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig, RandomizationConfig
from hmimic.sim.model import TERRAIN_BODY
from hmimic.sim.reference import clip_style_features
from hmimic.sim.replay import track
from hmimic.stages._robot import resolve_robot
from hmimic.stages._sim import load_reference, load_sim
from tests.sim.poses import random_pose


def test_model_structure_matches_the_robot(sim_model, data_dir):
    robot, m = sim_model
    assert m.nu == 31 and m.nq == 7 + 31 and m.nv == 6 + 31
    assert [m.actuator(i).name for i in range(m.nu)] == list(robot.actuated_joints)
    assert m.body_subtreemass[1] == pytest.approx(131.742, abs=1e-3)
    knee = m.joint("LLEG_JOINT3")
    assert m.dof_armature[knee.dofadr[0]] == pytest.approx(240**2 * 7e-6)
    np.testing.assert_allclose(m.actuator_forcerange[:, 1], robot.effort_max)
    np.testing.assert_allclose(m.jnt_range[1:], np.column_stack([robot.q_lower, robot.q_upper]))
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_kinematics_agree_with_pinocchio(sim_model):
    robot, m = sim_model
    d, q, quat = random_pose(robot, m, 4, [0.3, -0.2, 1.1])
    ids = [b for b in range(1, m.nbody) if m.body(b).name != TERRAIN_BODY]
    rot, pos = robot.frame_poses(q, [m.body(b).name for b in ids], d.qpos[:3], quat)
    np.testing.assert_allclose(pos, d.xpos[ids], atol=1e-6)
    np.testing.assert_allclose(rot, d.xmat[ids].reshape(-1, 3, 3), atol=1e-6)
    sites = ["L_SOLE", "R_SOLE", "L_TOE"]
    _, spos = robot.frame_poses(q, sites, d.qpos[:3], quat)
    np.testing.assert_allclose(spos, np.stack([d.site(s).xpos for s in sites]), atol=1e-6)


@pytest.mark.parametrize("timestep", [0.005, 0.002])
def test_pd_holds_the_stand_pose(sim_model, urdf, timestep):
    """At 5 ms (the default, 4 substeps per 50 Hz step) and 2 ms the stance holds 10 s."""
    robot, _ = sim_model
    _, m, _ = load_sim(resolve_robot(urdf), SimConfig(timestep_s=timestep))
    cfg = EnvConfig(num_envs=2, nthread=0, sim=SimConfig(timestep_s=timestep,
                                                         substeps=int(0.02 / timestep)))
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    z0 = env.qpos[:, 2].copy()
    target = np.tile(robot.stand_q(), (2, 1))
    for _ in range(500):
        res = env.step(target)
        assert not res.done.any()
    assert np.all(np.abs(env.qpos[:, 2] - z0) < 0.02)
    assert np.all(np.abs(env.qpos[:, 7:] - target).max() < 0.05)


def test_tracking_a_walk_clip_with_the_base_held(sim_model, retargeted):
    """The timestep/substeps/gains choice: PD tracking of a retargeted walk stays finite and
    within 0.06 rad mean joint error (measured 0.036) with the base held on the clip."""
    _, m = sim_model
    ref = load_reference(retargeted)
    walk = next(i for i, c in enumerate(ref.clips) if c.name == "cmu_02_01_walk")
    qpos, qvel = ref.states[walk]
    rep = track(m, qpos, qvel, ref.clips[walk].fps, hold_base=True)
    assert rep.finite and rep.frames == len(qpos) - 1
    assert rep.joint_err_mean_rad < 0.06


def test_reference_style_features_match_the_simulator(sim_model, retargeted):
    robot, m = sim_model
    ref = load_reference(retargeted)
    env = VecEnv(m, EnvConfig(num_envs=3, nthread=0), robot.stand_q(), ref, seed=1)
    for k, clip in enumerate(ref.clips[:2]):
        qpos, qvel = ref.states[k]
        frames = np.array([0, len(qpos) // 2, len(qpos) - 1])
        env.set_state(np.arange(3), qpos[frames], qvel[frames])
        np.testing.assert_allclose(env.style(), clip_style_features(clip)[frames], atol=1e-5)


def test_shapes_finiteness_and_determinism(sim_model, retargeted):
    robot, m = sim_model
    ref = load_reference(retargeted)
    cfg = EnvConfig(num_envs=4, nthread=2)

    def run(seed):
        env = VecEnv(m, cfg, robot.stand_q(), ref, seed=seed)
        obs = env.reset()
        rng = np.random.default_rng(seed)
        out = []
        for _ in range(20):
            a = robot.stand_q() + rng.normal(0, 0.05, size=(4, 31))
            res = env.step(a)
            out.append((res.obs, res.reward))
        assert obs.shape == (4, 102) and res.style.shape == (4, 78)
        assert all(np.isfinite(o).all() and np.isfinite(r).all() for o, r in out)
        assert set(res.terms) >= {"vel_lin", "vel_yaw", "action_rate", "torque", "joint_acc"}
        return out

    a, b, c = run(7), run(7), run(8)
    for (oa, ra), (ob, rb) in zip(a, b, strict=True):
        np.testing.assert_array_equal(oa, ob)
        np.testing.assert_array_equal(ra, rb)
    assert not np.array_equal(a[-1][0], c[-1][0])


def test_unstable_environment_is_reset_and_counted(sim_model):
    robot, m = sim_model
    env = VecEnv(m, EnvConfig(num_envs=3, nthread=0), robot.stand_q(), None, seed=0)
    env.reset()
    env.state[1, 1 + m.nq + 10] = np.nan  # corrupt one joint velocity
    res = env.step(np.tile(robot.stand_q(), (3, 1)))
    assert res.done[1] and not res.done[0] and res.info["unstable"] == 1
    assert np.isfinite(env.state).all() and env.unstable_resets == 1
    assert np.isfinite(res.reward).all()  # the unstable step scores finite terms throughout
    assert all(np.isfinite(v).all() for v in res.terms.values())


def test_randomization_ranges_and_pushes(sim_model):
    robot, m = sim_model
    rc = RandomizationConfig(enabled=True, pushes=True, push_interval_s=(0.1, 0.2))
    env = VecEnv(m, EnvConfig(num_envs=8, nthread=0, randomization=rc), robot.stand_q(), None,
                 seed=3)
    fr = np.array([e.geom_friction[0, 0] / m.geom_friction[0, 0] for e in env.models])
    assert fr.min() >= rc.friction[0] and fr.max() <= rc.friction[1] and np.ptp(fr) > 0
    kp = np.array([e.actuator_gainprm[:, 0] / m.actuator_gainprm[:, 0] for e in env.models])
    assert kp.min() >= rc.kp_scale[0] - 1e-12 and kp.max() <= rc.kp_scale[1] + 1e-12
    heavy = m.body_mass > 0  # the world and the static terrain body have no mass
    ms = np.array([e.body_mass[heavy] / m.body_mass[heavy] for e in env.models])
    assert ms.min() >= rc.mass_scale[0] - 1e-12 and ms.max() <= rc.mass_scale[1] + 1e-12
    env.reset()
    v0 = env.qvel[:, :2].copy()
    for _ in range(12):  # pushes every 0.1-0.2 s must have happened by 0.24 s
        env.step(np.tile(robot.stand_q(), (8, 1)))
    assert np.all(env.pushes.next_step > 10)  # rescheduled after firing
    assert not np.allclose(env.qvel[:, :2], v0)


def test_stairs_are_in_the_model(urdf):
    _, m, _ = load_sim(resolve_robot(urdf), SimConfig(), terrain="stairs", stair_height_m=0.05)
    names = [m.geom(i).name for i in range(m.ngeom)]
    steps = [n for n in names if n.startswith("stair_up")]
    assert len(steps) == 6
    top = m.geom("stair_up_5")
    assert 2 * top.size[2] == pytest.approx(0.30)


@pytest.mark.parametrize("pool", [0, 3])
def test_per_episode_physics_changes_at_a_reset_and_only_then(sim_model, pool):
    robot, m = sim_model
    rc = RandomizationConfig(enabled=True, per_episode=True, pool_size=pool)
    cfg = EnvConfig(num_envs=6, nthread=0, episode_length_s=0.1, randomization=rc)
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=2)
    env.reset()

    def physics() -> np.ndarray:
        return np.array([e.geom_friction[0, 0] for e in env.models])

    seen, changes = [physics()], 0
    for _ in range(12):  # 5-step episodes: every environment resets twice
        res = env.step(np.tile(robot.stand_q(), (6, 1)))
        now = physics()
        moved = ~np.isclose(now, seen[-1])
        assert not (moved & ~res.done).any()  # no environment changed physics mid-episode
        changes += int(moved.sum())
        seen.append(now)
    assert changes > 0  # and new episodes do get new physics
    lo, hi = rc.friction
    fr = np.concatenate(seen) / m.geom_friction[0, 0]
    assert fr.min() >= lo - 1e-9 and fr.max() <= hi + 1e-9
    if pool:
        assert len({id(e) for e in env.models}) <= pool  # K shared variants, not N copies


def test_feet_air_time_counts_swings_and_pays_at_touchdown(sim_model):
    robot, m = sim_model
    rew = {"feet_air_time": 1.0, "feet_air_time_target_s": 0.4}
    cfg = EnvConfig(num_envs=2, nthread=0, rewards=rew)
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    stand = np.tile(robot.stand_q(), (2, 1))
    dt = cfg.sim.timestep_s * cfg.sim.substeps
    env.step(stand)  # the stand pose starts just above the floor: a short "swing" first
    assert np.allclose(env.air_time, dt)
    for _ in range(5):
        env.step(stand)
    assert (env.air_time == 0.0).all()  # settled on both soles
    env.command[:] = [[0.5, 0.0, 0.0], [0.0, 0.0, 0.0]]  # env 1 stands: no payout
    env.air_time[:, 0] = 0.5  # the left sole "was in the air" for 0.5 s; it stands on the floor
    res = env.step(stand)
    np.testing.assert_allclose(res.terms["feet_air_time"], [0.5 + dt - 0.4, 0.0])
    assert (env.air_time == 0.0).all()  # both soles in contact: the swings are over
    assert env.weights["feet_air_time"] == 1.0


def _sensor_time_site_xpos(m, state, ctrl, substeps, sites):
    """World positions of `sites` by MuJoCo's own kinematics, at the time the env's sensors
    read after a step from `state`: before its last substep (sensors precede integration)."""
    import mujoco

    from hmimic.sim.backend import STATE_SPEC
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, state, STATE_SPEC)
    d.ctrl[:] = ctrl
    for _ in range(substeps - 1):
        mujoco.mj_step(m, d)
    mujoco.mj_kinematics(m, d)
    return np.stack([d.site_xpos[i] for i in sites])


def test_feet_slip_is_the_stance_soles_speed_from_their_world_positions(sim_model):
    """The slip term against MuJoCo's site positions, differenced over each step offline,
    through a sideways kick that makes the standing robot's feet slide."""
    import mujoco
    robot, m = sim_model
    cfg = EnvConfig(num_envs=2, nthread=0, rewards={"feet_slip": -1.0})
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    sites = [int(m.sensor_objid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n)])
             for n in ("l_sole_pos_base", "r_sole_pos_base")]
    stand = np.tile(robot.stand_q(), (2, 1))
    for _ in range(10):
        env.step(stand)
    env.kick(np.array([0]), np.array([[0.0, 1.5]]))
    dt, sub = cfg.sim.timestep_s * cfg.sim.substeps, cfg.sim.substeps
    seen, last = [], env.sole_pos_world()[:, :, :2]
    for _ in range(5):
        start = env.state.copy()
        res = env.step(stand)
        contact = np.stack([env.sensordata[:, env.sens[f"{k}_sole_contact"]][:, 0] > 0
                            for k in ("l", "r")], axis=1)
        for i in range(2):
            p = _sensor_time_site_xpos(m, start[i], env.action[i], sub, sites)
            np.testing.assert_allclose(env.sole_pos_world()[i], p, atol=1e-6)
            v = (p[:, :2] - last[i]) / dt
            want = np.sum(np.linalg.norm(v, axis=1) * contact[i])
            np.testing.assert_allclose(res.terms["feet_slip"][i], want, atol=1e-4)
        last = env.sole_pos_world()[:, :, :2]
        seen.append(res.terms["feet_slip"])
    seen = np.array(seen)
    assert seen[:, 0].max() > 0.05 and seen[:, 1].max() < 0.01  # the kicked robot's feet slide
    assert env.weights["feet_slip"] == -1.0


def test_heading_term_tracks_the_low_passed_yaw_rate(sim_model):
    """With rewards.yaw_rate_filter_s the heading term scores the yaw rate filtered from each
    episode's first step: checked against the same filter run offline on the simulated rates."""
    from hmimic.sim.rewards import velocity_tracking
    from hmimic.sim.spaces import quat_rotate

    robot, m = sim_model
    cfg = EnvConfig(num_envs=2, nthread=0, rewards={"yaw_rate_filter_s": 0.5},
                    episode_length_s=0.5)
    env = VecEnv(m, cfg, robot.stand_q(), None, seed=0)
    env.reset()
    rng = np.random.default_rng(0)
    w, ep = cfg.rewards, int(round(0.5 / env.dt))
    rates, terms, cmds = [], [], []
    for _ in range(ep - 1):  # the episode's steps before its reset
        q = np.tile(robot.stand_q(), (2, 1)) + rng.normal(0, 0.2, (2, m.nu))
        cmds.append(env.command.copy())
        res = env.step(q)
        assert not res.done.any()
        terms.append(res.terms["vel_yaw"])
        rates.append(quat_rotate(env.qpos[:, 3:7], env.qvel[:, 3:6])[:, 2])
    a, f, filtered = 1.0 - np.exp(-env.dt / 0.5), rates[0].copy(), []
    for t, r in enumerate(rates):
        f = f + a * (r - f) if t else f
        filtered.append(f)
        _, yaw = velocity_tracking(cmds[t][:, :2], np.zeros((2, 2)), cmds[t][:, 2], f,
                                   w.beta_lin, w.beta_yaw, w.lambda_lin, w.lambda_yaw,
                                   w.min_command)
        np.testing.assert_allclose(terms[t], yaw, rtol=1e-9, atol=1e-12)
    assert np.abs(rates).max() > 0.05  # the random targets make it turn
    assert np.std(filtered) < 0.8 * np.std(rates)
    res = env.step(np.tile(robot.stand_q(), (2, 1)))  # the last step: both reset after it
    assert res.done.all() and (env.steps == 0).all()
