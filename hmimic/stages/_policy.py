"""Shared by the stages (not a stage): a trained policy read from its checkpoint, and the
deployment files written from it (TorchScript, ONNX, policy.json).

The checkpoint is read once (`TrainedPolicy`); the robot comes from the run's record (runs from
before the robot spec: JAXON); gains and effort limits in policy.json are read from the compiled
MuJoCo model the policy was trained in, so they cannot disagree with the simulation."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import torch

from hmimic.errors import HmimicError
from hmimic.io.artifacts import (
    atomic_path,
    git_commit,
    make_meta,
    portable_path,
    sha256_file,
    write_json,
)
from hmimic.rl.actions import saved_scale_q
from hmimic.rl.build import make_env
from hmimic.rl.config import TrainConfig
from hmimic.rl.export import DeployedPolicy, layout
from hmimic.rl.networks import ActorCritic, Normalizer
from hmimic.robot.model import RobotModel
from hmimic.robot.spec import ResolvedRobot
from hmimic.sim.actuators import no_load_speed, pd_gains
from hmimic.sim.env import VecEnv
from hmimic.sim.model import stand_qpos
from hmimic.sim.obs_terms import policy_spec
from hmimic.stages._checkpoint import (
    check_fits_robot,
    checkpoint_of,
    config_from,
    read_checkpoint,
    run_config,
    run_robot,
)
from hmimic.stages._robot import robot_record
from hmimic.stages._sim import load_sim


@dataclass
class TrainedPolicy:
    policy: DeployedPolicy
    cfg: TrainConfig
    robot: RobotModel
    resolved: ResolvedRobot
    model: mujoco.MjModel  # the training physics (flat terrain)
    xml: str
    checkpoint: Path
    state: dict[str, Any]  # the checkpoint's contents
    saved: dict[str, Any]  # the run's config.json ({} without one)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic target joint positions for raw observations (N, obs)."""
        with torch.no_grad():
            return self.policy(torch.as_tensor(obs, dtype=torch.float32)).numpy().astype(float)


def evaluation_env(tp: TrainedPolicy, n: int, seed: int, model: mujoco.MjModel | None = None,
                   sim: Any = None, randomization: dict[str, Any] | None = None) -> VecEnv:
    """Envs for measuring a policy: the stand pose at reset, commands held (set by the
    protocol), episodes that only a fall ends; environment 0 has the nominal physics, the others
    draw theirs from the training ranges; pushes off unless `randomization` turns them on."""
    e = tp.cfg.env
    rc = e.randomization.model_copy(update={"enabled": n > 1, "pushes": False,
                                            "push_curriculum": False,
                                            **(randomization or {})})
    cmd = e.commands.model_copy(update={"resample_s": 1e6, "stand_prob": 0.0, "ramp_prob": 0.0,
                                        "mode": "uniform"})  # the protocol sets commands
    cfg = e.model_copy(update={"num_envs": n, "reference_init_prob": 0.0,
                               "episode_length_s": 1e4, "randomization": rc, "commands": cmd,
                               **({"sim": sim} if sim is not None else {})})
    env = make_env(cfg, tp.robot, model or tp.model, None, seed)
    env.models[0] = env.model  # environment 0: nominal physics
    env.models_changed()
    return env


def load_policy(run: Path, robot: ResolvedRobot | None = None) -> TrainedPolicy:
    """The deterministic policy of a run (checkpoint read once) and its robot and physics."""
    ckpt = checkpoint_of(run)
    s = read_checkpoint(ckpt)
    cfg = config_from(s["config"], ckpt)
    _, saved = run_config(run)
    resolved = run_robot(run, robot, s)
    check_fits_robot(s, ckpt, resolved)  # before the (slower) simulator is built
    rm, model, xml = load_sim(resolved, cfg.env.sim)
    obs_dim = policy_spec(rm.num_actuated, cfg.env.gait.nominal_period_s,
                          cfg.env.observations).size
    extra = s["ac"]["critic.0.weight"].shape[1] - obs_dim  # privileged value inputs
    ac = ActorCritic(obs_dim, rm.num_actuated, cfg.policy.actor_hidden, cfg.policy.critic_hidden,
                     cfg.policy.init_std, extra)
    ac.load_state_dict(s["ac"])
    norm = Normalizer(obs_dim)
    norm.load_state_dict(s["obs_norm"])
    offset = np.asarray(s.get("action_offset_q", rm.stand_q()), dtype=float)  # a = 0 pose
    scale = saved_scale_q(s, cfg.policy.action_scale, rm.num_actuated)
    pol = DeployedPolicy(ac, norm, torch.tensor(offset), torch.tensor(scale),
                         torch.tensor(rm.q_lower), torch.tensor(rm.q_upper)).eval()
    return TrainedPolicy(pol, cfg, rm, resolved, model, xml, ckpt, s, saved)


def deployment_block(tp: TrainedPolicy) -> dict[str, Any]:
    """What a runner needs besides the network: start pose, physics and PD model, lineage."""
    model, sim, saved = tp.model, tp.cfg.env.sim, tp.saved
    qpos0 = stand_qpos(model, tp.robot.stand_q())
    return {
        "initial_state": {"stand_q_rad": tp.robot.stand_q().tolist(),
                          "base_pos_m": qpos0[:3].tolist(), "base_quat_wxyz": qpos0[3:7].tolist(),
                          "base_height_note": "soles 2 mm above z = 0 in the stand pose"},
        "physics": {"engine": "mujoco", "timestep_s": sim.timestep_s, "substeps": sim.substeps,
                    "integrator": sim.integrator, "solver": "Newton",
                    "solver_iterations": sim.solver_iterations, "cone": sim.cone,
                    "impratio": sim.impratio, "contact_solref": list(sim.contact_solref),
                    "floor_friction": sim.floor_friction, "actuator": sim.actuator,
                    "no_load_speed_rad_s": [float(v) if np.isfinite(v) else None
                                            for v in no_load_speed(model)],
                    "armature_kgm2": model.dof_armature[6:].tolist(),
                    "joint_damping": model.dof_damping[6:].tolist(),
                    "robot_model": f"hmimic robot export, robot {tp.robot.config.name} "
                                   "(hmimic.sim.model)"},
        "termination": {"min_base_height_m": tp.cfg.env.min_base_height_m
                        if tp.cfg.env.min_base_height_m is not None
                        else tp.robot.config.termination_height_m},
        "robot": robot_record(tp.robot),
        "lineage": {"iteration": int(tp.state.get("iteration", -1)),
                    "samples": int(tp.state.get("samples", -1)),
                    "trained_at_commit": saved.get("meta", {}).get("git_commit"),
                    "exported_at_commit": git_commit(),
                    "training_inputs": {k: {"path": portable_path(v["path"]),
                                            "sha256": v["sha256"]}
                                        for k, v in saved.get("meta", {}).get("inputs",
                                                                              {}).items()},
                    "checkpoint": {"path": portable_path(tp.checkpoint),
                                   "sha256": sha256_file(tp.checkpoint)}},
    }


def write_policy_files(tp: TrainedPolicy, out: Path, onnx: bool = True) -> dict[str, Any]:
    """OUT.ts (TorchScript), OUT.json (layout, complete for deployment), OUT.onnx."""
    period, gait = tp.cfg.env.gait.clock_period_s, tp.cfg.env.gait
    obs_dim = policy_spec(tp.robot.num_actuated, gait.nominal_period_s,
                          tp.cfg.env.observations).size
    example = torch.zeros(1, obs_dim)
    ts_path = out.with_suffix(".ts")
    with atomic_path(ts_path) as tmp, torch.no_grad():
        torch.jit.trace(tp.policy, example).save(str(tmp))
    m = tp.model
    kp, kd = pd_gains(m)
    meta = layout(list(tp.robot.actuated_joints), kp.tolist(), kd.tolist(),
                  m.actuator_forcerange[:, 1].tolist(),
                  1.0 / (tp.cfg.env.sim.timestep_s * tp.cfg.env.sim.substeps),
                  deployment_block(tp), gait_period_s=period,
                  observations=tp.cfg.env.observations,
                  cadence=None if gait.cadence is None else
                  (gait.cadence, tp.cfg.env.rewards.min_command))
    meta["meta"] = make_meta(tp.cfg.model_dump(mode="json"),
                             {"checkpoint": tp.checkpoint,
                              "robot_model": Path(tp.resolved.model_path)})
    write_json(out.with_suffix(".json"), meta)
    res: dict[str, Any] = {"torchscript": str(ts_path), "layout": str(out.with_suffix(".json"))}
    if onnx:
        res |= _onnx(tp.policy, out.with_suffix(".onnx"), obs_dim)
    return res


def _onnx(pol: DeployedPolicy, path: Path, obs_dim: int) -> dict[str, Any]:
    try:
        import onnxruntime as ort
    except ImportError:
        raise HmimicError("ONNX export needs onnx and onnxruntime: pip install 'hmimic[export]'"
                          ) from None
    example = torch.zeros(1, obs_dim)
    with atomic_path(path, keep_suffix=True) as tmp, torch.no_grad():
        torch.onnx.export(pol, (example,), str(tmp), input_names=["obs"],
                          output_names=["target_q"], dynamic_axes={"obs": {0: "batch"}},
                          dynamo=False)
        sess = ort.InferenceSession(str(tmp), providers=["CPUExecutionProvider"])
        x = np.random.default_rng(0).normal(size=(64, obs_dim)).astype(np.float32)
        ref = pol(torch.from_numpy(x)).numpy()
        got = sess.run(None, {"obs": x})[0]
    err = float(np.abs(ref - got).max())
    if err > 1e-4:
        raise HmimicError(f"ONNX and torch outputs differ by {err:.2e}")
    return {"onnx": str(path), "onnx_max_abs_diff": err}
