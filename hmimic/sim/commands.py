"""Velocity commands: drawn per environment at reset and every `resample_s`, with a share of
zero (stand) commands and the curriculum's upper bound on the forward speed."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.env_config import CommandConfig

Array = NDArray[np.float64]


class CommandSampler:
    def __init__(self, cfg: CommandConfig, dt_s: float):
        self.cfg = cfg
        self.every = int(round(cfg.resample_s / dt_s))

    def sample(self, rng: np.random.Generator, command: Array, ids: NDArray[np.intp]) -> None:
        """Write new (vx, vy, yaw rate) commands into `command[ids]`."""
        c = self.cfg
        hi = min(c.lin_vel_x[1], c.max_lin_vel_x)
        command[ids, 0] = rng.uniform(c.lin_vel_x[0], hi, size=len(ids))
        command[ids, 1] = rng.uniform(*c.lin_vel_y, size=len(ids))
        command[ids, 2] = rng.uniform(*c.yaw_rate, size=len(ids))
        if c.stand_prob > 0:
            stand = ids[rng.random(len(ids)) < c.stand_prob]
            command[stand] = 0.0

    def resample_due(self, rng: np.random.Generator, command: Array,
                     steps: NDArray[np.int_]) -> None:
        """New commands for the environments whose episode step is a multiple of the period."""
        due = np.flatnonzero((steps % self.every == 0) & (steps > 0))
        if len(due):
            self.sample(rng, command, due)
