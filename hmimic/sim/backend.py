"""The physics behind the batch API: advance N environments by `substeps` physics steps under
zero-order-hold controls. `MujocoRollout` is CPU MuJoCo's thread-pooled `rollout`;
`hmimic.sim.backend_warp.WarpRollout` (MuJoCo Warp, CPU or CUDA) implements the same two
methods."""

from __future__ import annotations

from typing import Protocol

import mujoco
import numpy as np
from mujoco import rollout
from numpy.typing import NDArray

Array = NDArray[np.float64]
STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


class Backend(Protocol):
    def step(self, models: list[mujoco.MjModel], state: Array, ctrl: Array) -> tuple[Array,
                                                                                     Array]:
        """(N, nstate) states and (N, nsensordata) sensors after the substeps."""
        ...

    def forward(self, model: mujoco.MjModel, state: Array) -> Array:
        """Sensors of one state without stepping (after a reset)."""
        ...

    def models_changed(self) -> None:
        """The env's models (their randomised fields) changed: a device backend uploads them
        before its next step."""
        ...


class MujocoRollout:
    """CPU MuJoCo: one `rollout` call per policy step for all environments (GIL released)."""

    def __init__(self, model: mujoco.MjModel, n: int, substeps: int, nthread: int):
        self.substeps = substeps
        self.datas = [mujoco.MjData(model) for _ in range(max(nthread, 1))]
        self.runner = rollout.Rollout(nthread=nthread)
        nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        self._out_state = np.zeros((n, substeps, nstate))
        self._out_sens = np.zeros((n, substeps, model.nsensordata))
        self._ctrl = np.zeros((n, substeps, model.nu))

    def step(self, models: list[mujoco.MjModel], state: Array, ctrl: Array) -> tuple[Array,
                                                                                     Array]:
        self._ctrl[:] = ctrl[:, None, :]  # zero-order hold over the substeps
        self.runner.rollout(models, self.datas, state, self._ctrl, nstep=self.substeps,
                            state=self._out_state, sensordata=self._out_sens, skip_checks=True)
        return self._out_state[:, -1].copy(), self._out_sens[:, -1].copy()

    def forward(self, model: mujoco.MjModel, state: Array) -> Array:
        return host_forward(model, self.datas[0], state)

    def models_changed(self) -> None:
        """Nothing to do: `rollout` reads the models themselves at every step."""


def host_forward(model: mujoco.MjModel, d: mujoco.MjData, state: Array) -> Array:
    """Sensors of one full-physics state by C MuJoCo on the host (`d` is scratch)."""
    mujoco.mj_setState(model, d, state, STATE_SPEC)
    mujoco.mj_forward(model, d)
    return d.sensordata.copy()


def make_backend(name: str, model: mujoco.MjModel, n: int, substeps: int,
                 nthread: int, device: str = "cpu", per_env_models: bool = False) -> Backend:
    """`mujoco`: CPU MuJoCo (`nthread` threads; any list of models); `warp`: MuJoCo Warp on
    `device` (hmimic.sim.backend_warp, the optional extra), `per_env_models`: each
    environment its own randomised model fields."""
    if name == "mujoco":
        return MujocoRollout(model, n, substeps, nthread)
    if name == "warp":
        from hmimic.sim.backend_warp import WarpRollout

        return WarpRollout(model, n, substeps, device, per_env_models=per_env_models)
    raise ValueError(f"env.backend: unknown backend {name!r} (available: mujoco, warp)")
