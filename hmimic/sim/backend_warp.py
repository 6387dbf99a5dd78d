"""MuJoCo Warp behind the env's batch API (`env.backend: warp`): one world per environment on a
Warp device (`env.device`: cpu, cuda, cuda:N), the same two methods as the CPU backend.

Needs the optional extra (`pip install -e .[gpu]`: mujoco-warp and warp-lang, pinned to the
MuJoCo release hmimic runs). Warp computes in float32. Two ways to drive it: `step` (the
env's, today) takes and returns the env's float64 host arrays, copied to the device and back
each policy step; `torch_views` + `step_device` keep everything on the device: the views are
torch tensors aliasing the worlds' time, qpos, qvel, ctrl and sensordata (no copies, on the
Warp device: the CPU here, the GPU on CUDA), a controller writes ctrl into its view, steps, and
reads the state through the others, for terms written against the array API
(hmimic.sim.xp) to run where the physics is. Per-environment randomised models
(`per_env_models`, set when env.randomization is enabled): the fields hmimic's randomisation
sets (NOMINAL_FIELDS) are batched per world (mujoco_warp's `batch_sizes`) and uploaded from the
env's models when they change (`models_changed`: the physics event's draws, at start-up and at
episode ends, and a resume), not every step. The first step of a process compiles Warp's
kernels (about a minute on a CPU; cached in ~/.cache/warp afterwards)."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.errors import ConfigError
from hmimic.sim.backend import STATE_SPEC, host_forward
from hmimic.sim.randomization import NOMINAL_FIELDS

Array = NDArray[np.float64]
#: the full-physics state components this backend carries (MuJoCo's order): the others
#: (actuator activations, history, plugins, plasticity) must be empty in the model
CARRIED = (mujoco.mjtState.mjSTATE_TIME, mujoco.mjtState.mjSTATE_QPOS,
           mujoco.mjtState.mjSTATE_QVEL)


def _check_state_layout(model: mujoco.MjModel, spec: int) -> None:
    extra = spec & ~sum(int(c) for c in CARRIED)
    if extra and mujoco.mj_stateSize(model, extra):
        raise ConfigError("env.backend warp: the model has state beyond time, qpos and qvel "
                         "(actuator activations, history or plugins), which this backend "
                         "does not carry yet")


#: contacts allocated per world: G1 standing has 28 (its capsule feet), JAXON 8; Warp's
#: default constraint rows (64) overflow at G1's, and an overflow drops constraints silently
#: (a 0.1 rad divergence from C MuJoCo within 0.1 s)
NCONMAX = 64


class WarpRollout:
    """`substeps` mujoco_warp steps per policy step for all environments at once."""

    def __init__(self, model: mujoco.MjModel, n: int, substeps: int, device: str = "cpu",
                 state_spec: int = int(STATE_SPEC), per_env_models: bool = False):
        try:
            import mujoco_warp as mjw
            import warp as wp
        except ImportError:
            raise ConfigError("env.backend warp needs the optional extra: pip install -e "
                             "'.[gpu]' (mujoco-warp, warp-lang)") from None
        _check_state_layout(model, state_spec)
        self.wp, self.mjw, self.device, self.substeps = wp, mjw, device, substeps
        self.model, self.nq, self.nv = model, model.nq, model.nv
        self.cpu = mujoco.MjData(model)  # forward() of one state (resets)
        self.per_env = per_env_models
        self.models_stale = per_env_models  # upload the models' fields before the next step
        batch = {f: n for f in NOMINAL_FIELDS} if per_env_models else None
        with wp.ScopedDevice(device):
            self.m = mjw.put_model(model, batch_sizes=batch)
            self.d = mjw.put_data(model, mujoco.MjData(model), nworld=n,
                                  nconmax=NCONMAX, njmax=4 * NCONMAX + 2 * model.nv)
        # on a CUDA device the substeps run as one captured CUDA graph (captured at the first
        # step, after Warp has compiled its kernels; plain launches where capture fails)
        self.graph: Any = None
        self.capture = bool(wp.get_device(device).is_cuda)

    def _put(self, dst: Any, src: Array) -> None:
        dst.assign(self.wp.array(np.ascontiguousarray(src, dtype=np.float32),
                                 dtype=dst.dtype, device=self.device))

    def step(self, models: list[mujoco.MjModel], state: Array, ctrl: Array) -> tuple[Array,
                                                                                     Array]:
        if not self.per_env and any(m is not self.model for m in models):
            raise ConfigError("env.backend warp: this backend was built for one shared model; "
                             "per-environment models need it built with per_env_models (the "
                             "env does so when env.randomization.enabled is true)")
        nq, nv = self.nq, self.nv
        with self.wp.ScopedDevice(self.device):
            if self.per_env and self.models_stale:
                self._upload_models(models)
                self.models_stale = False
            self._put(self.d.time, state[:, 0])
            self._put(self.d.qpos, state[:, 1:1 + nq])
            self._put(self.d.qvel, state[:, 1 + nq:1 + nq + nv])
            self._put(self.d.ctrl, ctrl)
            self._substeps()
            out = np.concatenate([self.d.time.numpy()[:, None], self.d.qpos.numpy(),
                                  self.d.qvel.numpy()], axis=1).astype(np.float64)
            sens = self.d.sensordata.numpy().astype(np.float64)
        return out, sens

    def torch_views(self) -> dict[str, Any]:
        """torch tensors sharing the device arrays' memory (float32, worlds first): `time`
        (N,), `qpos` (N, nq), `qvel` (N, nv), `ctrl` (N, nu), `sensordata` (N, nsensordata).
        They stay valid across steps (the backend writes into the same arrays)."""
        wp = self.wp
        return {k: wp.to_torch(getattr(self.d, k))
                for k in ("time", "qpos", "qvel", "ctrl", "sensordata")}

    def step_device(self, models: list[mujoco.MjModel] | None = None) -> None:
        """The substeps from the device state as it is (the controls already in the ctrl
        view): nothing crosses to the host. `models`: the env's, uploaded where they changed."""
        with self.wp.ScopedDevice(self.device):
            if self.per_env and self.models_stale and models is not None:
                self._upload_models(models)
                self.models_stale = False
            self._substeps()

    def _upload_models(self, models: list[mujoco.MjModel]) -> None:
        """Each world's randomised fields from its environment's model."""
        for f in NOMINAL_FIELDS:
            dst = getattr(self.m, f)
            src = np.stack([getattr(m, f) for m in models]).astype(np.float32)
            dst.assign(self.wp.array(src, dtype=dst.dtype, device=self.device))

    def _substeps(self) -> None:
        if self.graph is not None:
            self.wp.capture_launch(self.graph)
            return
        if self.capture:
            self.capture = False  # one try
            try:
                with self.wp.ScopedCapture(device=self.device) as cap:
                    for _ in range(self.substeps):
                        self.mjw.step(self.m, self.d)
                self.graph = cap.graph
                self.wp.capture_launch(self.graph)
                return
            except Exception as e:  # noqa: BLE001 - a driver without graph support
                import warnings

                warnings.warn(f"env.backend warp: CUDA graph capture failed ({e}); stepping "
                              "with plain kernel launches", stacklevel=2)
        for _ in range(self.substeps):
            self.mjw.step(self.m, self.d)

    def models_changed(self) -> None:
        self.models_stale = self.per_env

    def forward(self, model: mujoco.MjModel, state: Array) -> Array:
        """Sensors of one state (after a reset), by C MuJoCo on the host."""
        return host_forward(model, self.cpu, state)
