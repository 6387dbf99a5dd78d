"""The algorithm object on any vectorised task (no style critic): the loop `hmimic bench ppo`
runs on gymnasium's MuJoCo tasks, with the same PPO code the humanoid trainer uses."""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from hmimic.rl.algorithm import AmpPpo

Array = np.ndarray


class VectorTask(Protocol):
    """N environments stepped together; done ones are reset inside `step`, which also returns
    the observation each environment ended its episode with (`final_obs`, else the new one)."""

    num_envs: int

    def reset(self) -> Array: ...

    def step(self, actions: Array) -> tuple[Array, Array, Array, Array, Array]:
        """obs, reward, terminated, truncated, final_obs."""
        ...


def learn_vector_task(alg: AmpPpo, task: VectorTask, total_steps: int,
                      act_low: Array, act_high: Array,
                      on_iteration: Callable[[int, dict[str, float]], None] | None = None
                      ) -> int:
    """Rollouts of `steps_per_env` and PPO updates until `total_steps` samples (whole rollouts:
    returns the samples done). Actions are clipped to the task's bounds for stepping; the
    sampled (unclipped) action is what PPO stores."""
    obs, done_steps = task.reset(), 0
    per_iteration = task.num_envs * alg.cfg.runner.steps_per_env
    while done_steps < total_steps:
        for _ in range(alg.cfg.runner.steps_per_env):
            a = alg.act(obs)
            obs, r, term, trunc, final = task.step(np.clip(a, act_low, act_high))
            alg.process_step(r, term | trunc, trunc & ~term, final)
        alg.finish_rollout(obs)
        metrics = alg.update()
        done_steps += per_iteration
        if on_iteration:
            on_iteration(done_steps, metrics)
    return done_steps
