"""The policy, its config and an env factory shared by the protocols."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np
import torch

from hmimic.robot.spec import ResolvedRobot
from hmimic.sim.env import VecEnv
from hmimic.stages._policy import evaluation_env, load_policy
from hmimic.stages.protocols.common import no_step_bound


class Context:
    """The policy, its config and an env factory shared by the protocols."""

    def __init__(self, run: Path, robot: ResolvedRobot | None, seed: int):
        # One intra-op thread: the policy's batches of a few envs gain nothing from more, and
        # more contend with the simulation (an evaluation beside two training runs on 2 cores
        # took over 30 min instead of 2.6; its gait table came out identical with 1 and 2).
        torch.set_num_threads(1)
        self.run, self.seed = run, seed
        self.tp = load_policy(run, robot)
        self.pol, self.cfg, self.robot = self.tp.policy, self.tp.cfg, self.tp.robot
        self.model, self.xml = self.tp.model, self.tp.xml
        self.names = list(self.robot.actuated_joints)

    @property
    def knees(self) -> tuple[int, int] | None:
        """The knee joints' indices (the spec's l_knee / r_knee roles), where it names both."""
        roles = self.robot.config.roles
        l, r = roles.get("l_knee"), roles.get("r_knee")
        return (self.names.index(l), self.names.index(r)) if l in self.names and \
            r in self.names else None

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.tp.act(obs)

    @functools.cached_property
    def support(self) -> tuple[np.ndarray, np.ndarray]:
        """The stand pose's CoM (3,) and sole footprint points (K, 2), once per context."""
        from hmimic.sim.model import stand_qpos, stand_support

        return stand_support(self.model, stand_qpos(self.model, self.robot.stand_q()))

    @functools.cached_property
    def no_step(self) -> dict[str, Any]:
        """The stand pose's no-step push bound (`no_step_bound`), once for push and stand."""
        return no_step_bound(self)

    def env(self, n: int, model: Any = None) -> VecEnv:
        return evaluation_env(self.tp, n, self.seed, model)
