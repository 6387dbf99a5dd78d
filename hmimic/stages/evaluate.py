"""Stage `evaluate` (first part): standing under pushes and forward speed of a trained run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from hmimic.eval.policy_eval import rollout_episode, summarize
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import RandomizationConfig
from hmimic.stages.export import load_policy
from hmimic.stages.sim import load_sim


def evaluate_run(run: Path, urdf: Path, num_envs: int = 32, seed: int = 12345,
                 speeds: tuple[float, ...] = (0.5, 1.0)) -> dict[str, Any]:
    pol, cfg, robot = load_policy(run, urdf)
    env_cfg = cfg.env.model_copy(update={
        "num_envs": num_envs, "reference_init_prob": 0.0, "episode_length_s": 20.0,
        "randomization": RandomizationConfig(enabled=False, pushes=True)})
    _, model, _ = load_sim(urdf, env_cfg.sim)

    def act(obs):
        with torch.no_grad():
            return pol(torch.as_tensor(obs, dtype=torch.float32)).numpy().astype(float)

    rc = env_cfg.randomization
    out: dict[str, Any] = {"run": str(run), "seed": seed, "num_envs": num_envs,
                           "pushes": {"max_velocity_change_m_s": rc.push_velocity_m_s,
                                      "interval_s": list(rc.push_interval_s)}}
    env = VecEnv(model, env_cfg, robot.stand_q(), None, seed)
    out["stand_pushes"] = summarize(rollout_episode(env, act, (0.0, 0.0, 0.0)))
    for v in speeds:
        env = VecEnv(model, env_cfg, robot.stand_q(), None, seed)
        out[f"forward_{v:g}"] = summarize(rollout_episode(env, act, (v, 0.0, 0.0)))
    return out
