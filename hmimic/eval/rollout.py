"""Roll a policy in the vectorised env and record what the physics did, step by step.

Everything recorded comes from the simulated state (base and sole positions, joint angles,
contact sensors), never from the policy's outputs. Each environment contributes its first
episode only: after a fall (or a time-out) it is marked dead and its later steps are ignored.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.eval.gait import yaw_of
from hmimic.sim.contacts import feet_contact_slip
from hmimic.sim.env import VecEnv
from hmimic.sim.model import sole_geoms
from hmimic.sim.support import GRAVITY_M_S2
from hmimic.sim.terrain import terrain_height

Array = NDArray[np.float64]
Policy = Callable[[Array], Array]
#: command schedule: (step index, time [s]) -> (N, 3) command (vx, vy, yaw rate)
Schedule = Callable[[int, float], Array]
#: called before each step with (env, step index): scripted pushes etc.
Hook = Callable[[VecEnv, int], None]


@dataclass
class Recording:
    """Per step (T) and environment (N): world-frame physics of the first episode."""

    dt_s: float
    base_pos_m: Array  # (T, N, 3)
    base_quat_wxyz: Array  # (T, N, 4)
    sole_pos_world_m: Array  # (T, N, 2, 3), left first
    ground_under_soles_m: Array  # (T, N, 2) terrain height under each sole
    sole_force_z_n: Array  # (T, N, 2) vertical contact force of each sole (sensor)
    q: Array  # (T, N, nu)
    style: Array  # (T, N, style_dim)
    command: Array  # (T, N, 3) the command each step ran under
    alive: NDArray[np.bool_]  # (T, N): step t belongs to the first episode
    fell_at: Array = field(default_factory=lambda: np.zeros(0))  # (N,) step of the fall or -1
    # (T, N, nu) joint speeds and the actuators' torque at the end of each step (the law's
    # numpy twin of MuJoCo's force, hmimic.sim.actuators), for power and saturation
    qvel: Array | None = None
    joint_torque_nm: Array | None = None
    body_weight_n: float = float("nan")  # the nominal model's total weight
    # (T, N, 2) contact-point speed of each foot (hmimic.sim.contacts; NaN: no contact), when
    # recorded with contact_slip=True
    contact_slip_m_s: Array | None = None

    @property
    def steps(self) -> int:
        return self.base_pos_m.shape[0]

    def env(self, i: int, start: int = 0, stop: int | None = None) -> dict[str, Array]:
        """One environment's arrays over [start, stop) (its living steps only)."""
        stop = self.steps if stop is None else stop
        live = np.flatnonzero(self.alive[start:stop, i]) + start
        keys = ["base_pos_m", "base_quat_wxyz", "sole_pos_world_m", "ground_under_soles_m",
                "sole_force_z_n", "q", "style", "command"]
        keys += [k for k in ("contact_slip_m_s", "qvel", "joint_torque_nm")
                 if getattr(self, k) is not None]
        return {k: getattr(self, k)[live, i] for k in keys}


def _snapshot(env: VecEnv) -> dict[str, Array]:
    s = env.sensordata
    soles = env.sole_pos_world()
    return {"base_pos_m": env.qpos[:, :3].copy(), "base_quat_wxyz": env.qpos[:, 3:7].copy(),
            "sole_pos_world_m": soles,
            "ground_under_soles_m": terrain_height(env.terrain_boxes, soles[..., :2]),
            "sole_force_z_n": np.abs(np.stack([s[:, env.sens["l_sole_contact"]][:, 3],
                                               s[:, env.sens["r_sole_contact"]][:, 3]], 1)),
            "q": env.qpos[:, 7:].copy(), "style": env.style(), "qvel": env.qvel[:, 6:].copy(),
            "joint_torque_nm": env.applied_torque()}


def record(env: VecEnv, policy: Policy, schedule: Schedule, steps: int,
           hooks: tuple[Hook, ...] = (), progress: Callable[[int], None] | None = None,
           contact_slip: bool = False) -> Recording:
    """Reset all environments to the stand pose, then step `steps` times under `schedule`
    (`contact_slip`: also each foot's contact-point speed, about 0.2 ms per env and step)."""
    env.reset()
    slip_args = (sole_geoms(env.model), mujoco.MjData(env.model)) if contact_slip else None
    frames: dict[str, list[Array]] = {}
    alive = np.ones(env.n, dtype=bool)
    alive_t = np.zeros((steps, env.n), dtype=bool)
    fell_at = np.full(env.n, -1)
    for t in range(steps):
        env.command[:] = schedule(t, t * env.dt)
        for h in hooks:
            h(env, t)
        # the command this step ran under (a reset inside the step draws a new one of its own)
        frames.setdefault("command", []).append(env.command.copy())
        res = env.step(policy(env.observe()))
        fell = res.done & ~res.timeout
        fell_at[alive & fell] = t
        alive &= ~res.done
        alive_t[t] = alive
        for k, v in _snapshot(env).items():
            frames.setdefault(k, []).append(v)
        if slip_args is not None:
            frames.setdefault("contact_slip_m_s", []).append(
                feet_contact_slip(env.models, env.state, *slip_args))
        if progress:
            progress(t)
    arr = {k: np.stack(v) for k, v in frames.items()}
    weight = float(env.model.body_mass.sum()) * GRAVITY_M_S2
    return Recording(env.dt, alive=alive_t, fell_at=fell_at, body_weight_n=weight, **arr)


def heading_hold(gain_per_s: float, max_rate_rad_s: float = 0.5) -> Hook:
    """A joystick's heading mode, closed at the command level: each step the yaw-rate command
    becomes the schedule's plus gain x (target heading - measured heading), capped at
    +-max_rate_rad_s; the target starts at each robot's heading at step 0 and integrates the
    schedule's yaw-rate commands. The heading is read from the simulated base; the policy still
    sees only a yaw-rate command, as in training."""
    state: dict[str, Array] = {}

    def hook(env: VecEnv, t: int) -> None:
        psi = yaw_of(env.qpos[:, 3:7])
        if t == 0:
            state["target"] = psi.copy()
        err = np.angle(np.exp(1j * (state["target"] - psi)))  # wrapped to (-pi, pi]
        scheduled = env.command[:, 2].copy()
        env.command[:, 2] = scheduled + np.clip(gain_per_s * err, -max_rate_rad_s,
                                                max_rate_rad_s)
        state["target"] = state["target"] + scheduled * env.dt
    return hook


def constant(command: tuple[float, float, float], n: int) -> Schedule:
    c = np.tile(np.asarray(command, dtype=float), (n, 1))
    return lambda t, s: c


def ramp(v_max: float, accel: float, n: int, hold_s: float = 2.0) -> Schedule:
    """Forward command 0 for hold_s, then up at `accel` [m/s^2] to v_max, then held."""
    def f(t: int, s: float) -> Array:
        v = float(np.clip((s - hold_s) * accel, 0.0, v_max))
        return np.tile([v, 0.0, 0.0], (n, 1))
    return f
