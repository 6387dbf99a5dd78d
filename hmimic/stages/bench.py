"""Benchmarks of the stages, each printed next to the limit it is measured against."""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from hmimic.errors import ConfigError
from hmimic.io.bvh import read_bvh
from hmimic.rl.build import make_env
from hmimic.robot.spec import ResolvedRobot
from hmimic.sim.backend import STATE_SPEC
from hmimic.sim.env_config import EnvConfig
from hmimic.skeleton.tree import forward_kinematics, skeleton_from_bvh
from hmimic.stages._config import resolve
from hmimic.stages._robot import robot_for_input
from hmimic.stages._sim import build_runner, index_robot, load_sim

Robot = ResolvedRobot | None  # an explicit --robot, or None: the input's


def best_of(fn: Callable[[], Any], repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _motion_text(path: Path) -> str:
    text = path.read_text()
    return text[text.index("Frame Time:"):].split("\n", 1)[1]


def _float_parse(text: str) -> np.ndarray:
    return np.array(text.split(), dtype=np.float64)


def bench_bvh(clips: list[Path], repeat: int = 5) -> list[dict[str, Any]]:
    """Per clip: BVH parse and vectorised FK throughput; the limit for parsing is numpy's own
    float parsing of the same MOTION text (what any parser of these numbers must do)."""
    rows = []
    for path in clips:
        clip = read_bvh(path)
        skel, motion, _ = skeleton_from_bvh(clip)
        text = _motion_text(path)
        t_parse = best_of(functools.partial(read_bvh, path), repeat)
        t_raw = best_of(functools.partial(_float_parse, text), repeat)
        t_fk = best_of(functools.partial(forward_kinematics, skel.parents, motion.local_rot,
                                         motion.local_pos_m), repeat)
        f, j = clip.num_frames, len(clip.joints)
        rows.append({"clip": path.name, "frames": f, "joints": j,
                     "parse_frames_per_s": f / t_parse, "numpy_float_parse_frames_per_s": f / t_raw,
                     "parse_ratio": t_raw / t_parse, "fk_frames_per_s": f / t_fk,
                     "fk_joint_transforms_per_s": f * j / t_fk})
    return rows


def bench_retarget(clip_path: Path, robot_ref: ResolvedRobot, cfg: Any = None) -> dict[str, Any]:
    """IK frames/s of hmimic's solver and of a mink baseline on the same targets and model."""
    from hmimic.eval.ik_baseline import (
        mujoco_fixed_base,
        mujoco_fixed_base_mjcf,
        run_mink,
        trajectory_metrics,
    )
    from hmimic.io.robot_files import urdf_without_geometry
    from hmimic.retarget import pipeline as pl
    from hmimic.retarget.config import RetargetConfig
    from hmimic.robot.kinematics import fk_frames
    from hmimic.stages._clips import ClipJob, prepare_clip

    cfg = cfg or RetargetConfig(filmstrip=False)
    pc = prepare_clip(ClipJob(clip_path, robot_ref, Path("/dev/null"), None, cfg, True))
    robot, prob, binding = pc.robot, pc.problem, pc.binding
    frames = tuple([k.robot for k in binding.key_joints[1:]] +
                   [e.robot_frame for e in binding.end_effectors])
    dt = 1.0 / cfg.fps
    tg, _, ew, _ = pl.solver_targets(pc.motion, binding, prob.n_ee, pc.sole_corners_m, cfg,
                                     pc.skip)
    x, fails, ours_fps = pl.solve_sequence(prob, tg, pc.limits, cfg, dt, ew)
    key, eep, eer = tg.local()
    if str(robot_ref.model_path).endswith(".xml"):
        model = mujoco_fixed_base_mjcf(str(robot_ref.model_path), robot.config)
    else:
        model = mujoco_fixed_base(urdf_without_geometry(robot_ref.model_path), robot.config)
    q_mink, mink_fps = run_mink(model, robot.actuated_joints, robot.nominal_q, robot.v_max,
                                list(frames[:prob.n_key]), list(frames[prob.n_key:]), key[:, 1:],
                                eep, eer, dt, cfg.rot_weight_m_per_rad)
    rows = {}
    for name, q, fps in (("hmimic", x, ours_fps), ("mink", q_mink, mink_fps)):
        _, fp = fk_frames(prob.tree, q)
        err = np.linalg.norm(fp[:, :prob.n_key] - key[:, 1:], axis=-1)
        rows[name] = {"frames_per_s": fps, **trajectory_metrics(q, err, robot.q_lower,
                                                                 robot.q_upper, robot.v_max,
                                                                 dt)}
    return {"clip": clip_path.name, "frames": len(key), "solver_failures": fails, **rows}


def bench_train(robot_ref: Robot, index: Path, iterations: int = 4,
                num_envs: int | None = None, preset: str = "demo",
                compile_loss: bool | None = None, rounds: int = 5,
                sets: dict[str, Any] | None = None) -> dict[str, Any]:
    """Training samples/s against env-only stepping of the trainer's own envs (the same
    randomisation and pushes), in `rounds` interleaved rounds (median); and the update cost.
    `sets`: config overrides (e.g. {"runner": {"device": "cuda"}})."""
    from hmimic.rl.config import PRESETS, TrainConfig

    over: dict[str, Any] = {} if compile_loss is None else {"runner": {"compile": compile_loss}}
    if num_envs:
        over["env"] = {"num_envs": num_envs}
    if preset not in PRESETS:
        raise ConfigError(f"--preset: unknown {preset!r}; valid: {', '.join(PRESETS)}")
    cfg = resolve(TrainConfig, preset=PRESETS[preset], flags=over, sets=sets)
    robot = robot_for_input(robot_ref, index_robot(index), str(index))
    runner = build_runner(cfg, robot, index)
    runner.train_iteration()  # warm-up (and the compile, if any)
    n = cfg.env.num_envs * cfg.runner.steps_per_env
    action = np.tile(runner.stand_q, (cfg.env.num_envs, 1))
    ms, train_rates, env_rates = [], [], []
    for _ in range(rounds):
        got = [runner.train_iteration() for _ in range(iterations)]
        ms += got
        train_rates.append(n * len(got) / sum(m["collect_s"] + m["update_s"] for m in got))
        env_rates.append(_rate(lambda: runner.env.step(action), 2.0, warmup=1)
                         * cfg.env.num_envs)
    ratios = [t / e for t, e in zip(train_rates, env_rates, strict=True)]
    return {"preset": preset, "compile": runner.alg.compiled, "num_envs": cfg.env.num_envs,
            "steps_per_env": cfg.runner.steps_per_env, "rounds": rounds,
            "randomization": cfg.env.randomization.model_dump(mode="json"),
            "train_samples_per_s": float(np.median(train_rates)),
            "env_only_steps_per_s": float(np.median(env_rates)),
            "ratio": float(np.median(ratios)), "ratios": ratios,
            "collect_s_per_iteration": float(np.mean([m["collect_s"] for m in ms])),
            "update_s_per_iteration": float(np.mean([m["update_s"] for m in ms])),
            "update_us_per_sample": 1e6 * float(np.mean([m["update_s"] for m in ms])) / n}


def bench_sim(robot_ref: ResolvedRobot, num_envs: int, seconds: float, nthread: int = 2,
              randomize: bool = False, pool_size: int = 0, rounds: int = 5,
              backend: str = "mujoco", device: str = "cpu") -> dict[str, Any]:
    """Env policy steps/s against two limits, measured in interleaved rounds (median; this
    machine's speed drifts): raw `rollout` stepping of the nominal model (one shared model,
    same substeps) and, with `randomize`, raw stepping of the env's own randomised models
    from its states (the same physics without the env around it). `randomize`: new physics
    per episode (2 s episodes, so resets are part of the cost) and base pushes; `pool_size`
    K shares K variants. `backend: warp` steps the env on MuJoCo Warp on `device` (nominal
    physics only), measured beside the bare Warp stepping and C MuJoCo on every CPU core."""
    if backend == "warp" and randomize:
        raise ConfigError("bench sim --backend warp: the Warp backend has no per-environment "
                          "randomised physics yet; drop --randomize")
    rc = {"enabled": True, "pushes": True, "per_episode": True, "pool_size": pool_size} \
        if randomize else {}
    cfg = EnvConfig.model_validate({"num_envs": num_envs, "nthread": nthread,
                                    "randomization": rc, "backend": backend, "device": device,
                                    "episode_length_s": 2.0 if randomize else 20.0})
    robot, model, _ = load_sim(robot_ref, cfg.sim)
    env = make_env(cfg, robot, model, None, seed=0)
    env.reset()
    action = np.tile(robot.stand_q(), (num_envs, 1))
    cores = os.cpu_count() or 1
    sides = {"env": lambda: env.step(action),
             "raw_nominal": _raw_stepper(model, [model] * num_envs, env.state, action,
                                         cfg.sim.substeps, cores if backend == "warp"
                                         else nthread)}
    if randomize:
        sides["raw_same_physics"] = _raw_stepper(model, env.models, env.state, action,
                                                 cfg.sim.substeps, nthread)
    if backend == "warp":
        sides["raw_backend"] = _backend_stepper(env, action)
    med, rates = _interleaved(sides, seconds, rounds, num_envs)
    out = {"num_envs": num_envs, "nthread": nthread, "substeps": cfg.sim.substeps,
           "timestep_s": cfg.sim.timestep_s, "rounds": rounds, "backend": backend,
           "device": device, "env_steps_per_s": med["env"],
           "raw_policy_steps_per_s": med["raw_nominal"],
           "ratio": med["env"] / med["raw_nominal"], "randomize": randomize,
           "pool_size": pool_size, "rates_per_round": rates,
           "state_size": int(mujoco.mj_stateSize(model, STATE_SPEC))}
    if randomize:
        out["raw_same_physics_steps_per_s"] = med["raw_same_physics"]
        out["ratio_same_physics"] = med["env"] / med["raw_same_physics"]
    if backend == "warp":  # C MuJoCo's raw side ran on every core here
        out |= {"raw_nominal_threads": cores, "raw_backend_steps_per_s": med["raw_backend"],
                "ratio_backend": med["env"] / med["raw_backend"]}
    return out


def _interleaved(sides: dict[str, Callable[[], Any]], seconds: float, rounds: int,
                 num_envs: int) -> tuple[dict[str, float], dict[str, list[float]]]:
    """Median policy steps/s of each side over `rounds` interleaved rounds."""
    per_round = seconds / rounds
    rates: dict[str, list[float]] = {k: [] for k in sides}
    for _ in range(rounds):
        for k, fn in sides.items():
            rates[k].append(_rate(fn, per_round) * num_envs)
    return {k: float(np.median(v)) for k, v in rates.items()}, rates


def _backend_stepper(env: Any, action: np.ndarray) -> Callable[[], None]:
    """The env's own physics backend stepped alone (no observations, rewards or resets)."""
    state = env.state.copy()
    models = env.models
    ctrl = np.asarray(action, dtype=np.float64)

    def step() -> None:
        out, _ = env.backend.step(models, state, ctrl)
        state[:] = out
    return step


def _raw_stepper(model: mujoco.MjModel, models: list, state0: np.ndarray, action: np.ndarray,
                 substeps: int, nthread: int) -> Callable[[], None]:
    """One bare `rollout` call per policy step of `models` from (a copy of) `state0`."""
    from mujoco import rollout

    datas = [mujoco.MjData(model) for _ in range(max(nthread, 1))]
    state = state0.copy()
    ctrl = np.tile(action[:, None, :], (1, substeps, 1))
    out = np.zeros((len(models), substeps, state.shape[1]))
    sens = np.zeros((len(models), substeps, model.nsensordata))
    runner = rollout.Rollout(nthread=nthread)
    models = list(models)

    def step() -> None:
        runner.rollout(models, datas, state, ctrl, nstep=substeps, state=out, sensordata=sens,
                       skip_checks=True)
        state[:] = out[:, -1]
    return step


def _rate(fn, seconds: float, warmup: int = 5) -> float:
    for _ in range(warmup):
        fn()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        fn()
        n += 1
    return n / (time.perf_counter() - t0)
