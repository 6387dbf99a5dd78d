"""Stage `export`: a trained run -> TorchScript + ONNX policy and a layout JSON."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from hmimic.errors import HmimicError, InputFileError
from hmimic.io.artifacts import atomic_path, make_meta, write_json
from hmimic.rl.config import TrainConfig
from hmimic.rl.export import DeployedPolicy, layout
from hmimic.rl.networks import ActorCritic, Normalizer
from hmimic.robot.config import load_robot_config
from hmimic.robot.model import load_robot
from hmimic.sim.spaces import POLICY_OBS_DIM


def load_policy(run: Path, urdf: Path) -> tuple[DeployedPolicy, TrainConfig, Any]:
    ckpt = run / "checkpoint.pt" if run.is_dir() else run
    if not ckpt.is_file():
        raise InputFileError(ckpt, "no checkpoint (train first, or point at checkpoint.pt)")
    s = torch.load(ckpt, map_location="cpu", weights_only=False)
    cfg = TrainConfig.model_validate(s["config"])
    robot = load_robot(load_robot_config(), urdf)
    extra = s["ac"]["critic.0.weight"].shape[1] - POLICY_OBS_DIM  # privileged value inputs
    ac = ActorCritic(POLICY_OBS_DIM, robot.num_actuated, cfg.actor_hidden, cfg.critic_hidden,
                     cfg.init_std, extra)
    ac.load_state_dict(s["ac"])
    norm = Normalizer(POLICY_OBS_DIM)
    norm.load_state_dict(s["obs_norm"])
    pol = DeployedPolicy(ac, norm, torch.tensor(robot.stand_q()), cfg.action_scale,
                         torch.tensor(robot.q_lower), torch.tensor(robot.q_upper)).eval()
    return pol, cfg, robot


def deployment_block(run: Path, cfg: TrainConfig, robot: Any, urdf: Path) -> dict[str, Any]:
    """What a runner needs besides the network: start pose, physics and PD model, lineage."""
    import json

    from hmimic.io.artifacts import git_commit, portable_path, sha256_file
    from hmimic.sim.model import stand_qpos
    from hmimic.stages.sim import load_sim

    ckpt = run / "checkpoint.pt" if run.is_dir() else run
    _, model, _ = load_sim(urdf, cfg.env.sim)
    qpos0 = stand_qpos(model, robot.stand_q())
    sim = cfg.env.sim
    cfg_json = ckpt.parent / "config.json"
    saved = json.loads(cfg_json.read_text()) if cfg_json.is_file() else {}
    state = torch.load(ckpt, map_location="cpu", weights_only=False)
    return {
        "initial_state": {"stand_q_rad": robot.stand_q().tolist(),
                          "base_pos_m": qpos0[:3].tolist(), "base_quat_wxyz": qpos0[3:7].tolist(),
                          "base_height_note": "soles 2 mm above z = 0 in the stand pose"},
        "physics": {"engine": "mujoco", "timestep_s": sim.timestep_s, "substeps": sim.substeps,
                    "integrator": sim.integrator, "solver": "Newton",
                    "solver_iterations": sim.solver_iterations, "cone": sim.cone,
                    "impratio": sim.impratio, "contact_solref": list(sim.contact_solref),
                    "floor_friction": sim.floor_friction, "actuator": "position",
                    "armature_kgm2": model.dof_armature[6:].tolist(),
                    "joint_damping": model.dof_damping[6:].tolist(),
                    "robot_model": f"hmimic robot export {urdf.name} (hmimic.sim.model)"},
        "lineage": {"iteration": int(state.get("iteration", -1)),
                    "samples": int(state.get("samples", -1)),
                    "trained_at_commit": saved.get("meta", {}).get("git_commit"),
                    "exported_at_commit": git_commit(),
                    "training_inputs": {k: {"path": portable_path(v["path"]),
                                            "sha256": v["sha256"]}
                                        for k, v in saved.get("meta", {}).get("inputs",
                                                                              {}).items()},
                    "checkpoint": {"path": portable_path(ckpt), "sha256": sha256_file(ckpt)}},
    }


def export_run(run: Path, urdf: Path, out: Path, onnx: bool = True) -> dict[str, Any]:
    pol, cfg, robot = load_policy(run, urdf)
    example = torch.zeros(1, POLICY_OBS_DIM)
    ts_path = out.with_suffix(".ts")
    with atomic_path(ts_path) as tmp, torch.no_grad():
        torch.jit.trace(pol, example).save(str(tmp))
    gains = [cfg.env.sim.gains_for(j) for j in robot.actuated_joints]
    meta = layout(list(robot.actuated_joints), [g.kp for g in gains], [g.kd for g in gains],
                  robot.effort_max.tolist(), 1.0 / (cfg.env.sim.timestep_s * cfg.env.sim.substeps),
                  deployment_block(run, cfg, robot, urdf))
    ckpt = run / "checkpoint.pt" if run.is_dir() else run
    meta["meta"] = make_meta(cfg.model_dump(mode="json"), {"checkpoint": ckpt, "urdf": urdf})
    write_json(out.with_suffix(".json"), meta)
    res: dict[str, Any] = {"torchscript": str(ts_path), "layout": str(out.with_suffix(".json"))}
    if onnx:
        res |= _onnx(pol, out.with_suffix(".onnx"))
    return res


def _onnx(pol: DeployedPolicy, path: Path) -> dict[str, Any]:
    try:
        import onnxruntime as ort
    except ImportError:
        raise HmimicError("ONNX export needs onnx and onnxruntime: pip install 'hmimic[export]'"
                          ) from None
    example = torch.zeros(1, POLICY_OBS_DIM)
    with atomic_path(path, keep_suffix=True) as tmp, torch.no_grad():
        torch.onnx.export(pol, (example,), str(tmp), input_names=["obs"],
                          output_names=["target_q"], dynamic_axes={"obs": {0: "batch"}},
                          dynamo=False)
        sess = ort.InferenceSession(str(tmp), providers=["CPUExecutionProvider"])
        x = np.random.default_rng(0).normal(size=(64, POLICY_OBS_DIM)).astype(np.float32)
        ref = pol(torch.from_numpy(x)).numpy()
        got = sess.run(None, {"obs": x})[0]
    err = float(np.abs(ref - got).max())
    if err > 1e-4:
        raise HmimicError(f"ONNX and torch outputs differ by {err:.2e}")
    return {"onnx": str(path), "onnx_max_abs_diff": err}
