"""Policy checks in the vectorised env: survival under pushes, and forward speed at fixed
commands. Deterministic (mean) actions, fixed evaluation seed."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.env import VecEnv

Array = NDArray[np.float64]


def rollout_episode(env: VecEnv, policy: Callable[[Array], Array], command: tuple[float, float,
                    float] | None) -> dict[str, Any]:
    """One episode per environment from the stand pose; returns lengths and mean speeds.

    Environments that end early are not restarted in the statistics (first episode only)."""
    obs = env.reset()
    alive = np.ones(env.n, dtype=bool)
    length = np.zeros(env.n)
    dist = np.zeros(env.n)
    if command is not None:
        env.command[:] = command
        obs = env.observe()
    for _ in range(env.max_steps):
        if command is not None:
            env.command[:] = command
            obs[:, 3:6] = command
        x_before = env.qpos[:, 0].copy()
        res = env.step(policy(obs))
        moved = np.where(res.done, 0.0, env.qpos[:, 0] - x_before)
        dist += np.where(alive, moved, 0.0)
        length += alive
        alive &= ~res.done  # falls and time-outs both end the first episode
        obs = res.obs
        if not alive.any():
            break
    return {"episode_length_steps": length, "max_steps": env.max_steps,
            "mean_speed_m_s": dist / np.maximum(length * env.dt, 1e-9)}


def summarize(ep: dict[str, Any]) -> dict[str, float]:
    frac = ep["episode_length_steps"] / ep["max_steps"]
    return {"mean_episode_length_fraction": float(frac.mean()),
            "mean_episode_length_s": float(ep["episode_length_steps"].mean() * 0.02),
            "mean_speed_m_s": float(ep["mean_speed_m_s"].mean())}
