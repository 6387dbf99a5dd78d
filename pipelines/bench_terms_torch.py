"""What torch on CPU would cost against NumPy in the env step (issue 41, item 2): the env step's
share spent outside the physics (signals, the reward's term loop, observation, style features)
in NumPy, and the same term arithmetic on torch CPU tensors (float64, shared memory with the
NumPy arrays, no copies). Interleaved rounds, medians; run with nothing else on the machine.

    .venv/bin/python pipelines/bench_terms_torch.py [--envs 64] [--rounds 5] [--steps 200]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch

from hmimic.sim.config import SimConfig
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.reward_terms import compute_terms
from hmimic.stages._robot import resolve_robot
from hmimic.stages._sim import load_sim


def torch_terms(env: VecEnv, sig) -> dict[str, torch.Tensor]:
    """The same arithmetic as hmimic.sim.reward_terms on torch tensors viewing the arrays."""
    t = torch.from_numpy
    w = env.cfg.rewards
    cmd, lin, yaw = t(env.command), t(sig.lin_vel_local), t(sig.yaw_rate)
    a, a1, a2 = t(env.action), t(env.last_action), t(env.last_last_action)
    lin_norm = torch.clamp(torch.linalg.norm(cmd[:, :2], dim=-1), min=w.min_command)
    yaw_norm = torch.clamp(cmd[:, 2].abs(), min=w.min_command)
    err_lin = ((cmd[:, :2] - lin[:, :2]) ** 2).sum(-1)
    moving = torch.linalg.norm(cmd[:, :2], dim=-1) > w.min_command
    contact = t(sig.contact)
    return {
        "vel_lin": w.beta_lin * torch.exp(-err_lin / (w.lambda_lin * lin_norm)),
        "vel_yaw": w.beta_yaw * torch.exp(-(cmd[:, 2] - yaw) ** 2 / (w.lambda_yaw * yaw_norm)),
        "action_rate": ((a - a1) ** 2).sum(-1),
        "action_jerk": ((a - 2.0 * a1 + a2) ** 2).sum(-1),
        "torque": (t(sig.tau) ** 2).sum(-1),
        "joint_acc": (((t(env.qvel[:, 6:]) - t(env.last_dq)) / env.dt) ** 2).sum(-1),
        "termination": t(sig.fell).double(),
        "feet_air_time": torch.where(moving, ((t(sig.air_time_s) - w.feet_air_time_target_s)
                                              * t(sig.touchdown)).sum(-1), 0.0),
        "feet_slip": torch.where(t(sig.bad), 0.0, (torch.linalg.norm(
            t(sig.sole_vel_world_xy), dim=-1) * contact).sum(-1)),
    }


def _timed(fn, steps: int) -> float:
    t0 = time.perf_counter()
    for _ in range(steps):
        fn()
    return (time.perf_counter() - t0) / steps * 1e6  # us per call


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=64)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args()
    torch.set_num_threads(1)
    robot, model, _ = load_sim(resolve_robot("jaxon"), SimConfig())
    env = VecEnv(model, EnvConfig(num_envs=args.envs), robot.stand_q(), None, seed=0)
    env.reset()
    target = np.tile(robot.stand_q(), (args.envs, 1))
    env.step(target)
    bad = np.zeros(args.envs, dtype=bool)
    rows = {"env_step_us": [], "numpy_outside_physics_us": [], "numpy_terms_us": [],
            "torch_terms_us": []}
    for _ in range(args.rounds):  # interleaved: one of each per round
        rows["env_step_us"].append(_timed(lambda: env.step(target), args.steps))
        sig = env._signals(bad)
        rows["numpy_outside_physics_us"].append(_timed(
            lambda: (compute_terms(env, env._signals(bad)), env.observe(), env.style()),
            args.steps))
        rows["numpy_terms_us"].append(_timed(lambda s=sig: compute_terms(env, s), args.steps))
        rows["torch_terms_us"].append(_timed(lambda s=sig: torch_terms(env, s), args.steps))
    ours = compute_terms(env, sig)
    theirs = torch_terms(env, sig)
    same = {k: float(np.abs(ours[k] - theirs[k].numpy()).max()) for k in theirs}
    med = {k: float(np.median(v)) for k, v in rows.items()}
    print(json.dumps({"envs": args.envs, "rounds": args.rounds, "steps": args.steps,
                      "median": med, "max_abs_difference": same,
                      "share_outside_physics": med["numpy_outside_physics_us"]
                      / med["env_step_us"]}, indent=1))


if __name__ == "__main__":
    main()
