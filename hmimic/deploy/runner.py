"""Standalone deployment runner: an exported ONNX policy, its layout JSON and a MuJoCo model.

It rebuilds observations from the layout alone (no hmimic.sim.env, no training code): base
gyro, command, projected gravity, joint positions and velocities, last target; applies the PD
law of the layout through MuJoCo position actuators; and can run under physics setups other
than training's (timestep, solver, cone, contact softness, friction, mass, motor strength,
action latency, observation noise). Quaternions (w, x, y, z).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Setup:
    """One physics setup; defaults reproduce the layout's training physics."""

    name: str = "training"
    timestep_s: float | None = None  # None: the layout's; substeps follow the policy rate
    solver: str | None = None  # "Newton", "CG", "PGS"
    cone: str | None = None  # "pyramidal", "elliptic"
    solref_timeconst: float | None = None  # contact softness
    friction: float | None = None  # all geoms' sliding friction
    mass_scale: float = 1.0
    motor_strength: float = 1.0  # scales the effort limits
    latency_steps: int = 0  # policy steps between observation and applied action
    obs_noise: float = 0.0  # std of Gaussian noise on gyro, gravity, q, dq
    extra: dict[str, Any] = field(default_factory=dict)


def load_layout(path: str) -> dict[str, Any]:
    import json
    with open(path) as f:
        return json.load(f)


def build_model(mjcf_xml: str, layout: dict[str, Any], setup: Setup) -> tuple[mujoco.MjModel,
                                                                              int]:
    """The model under `setup`, and the physics steps per policy step."""
    m = mujoco.MjModel.from_xml_string(mjcf_xml)
    phys = layout["physics"]
    ts = setup.timestep_s or phys["timestep_s"]
    m.opt.timestep = ts
    substeps = max(1, int(round(1.0 / layout["policy_hz"] / ts)))
    if setup.solver:
        m.opt.solver = getattr(mujoco.mjtSolver, f"mjSOL_{setup.solver.upper()}")
    if setup.cone:
        m.opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{setup.cone.upper()}")
    if setup.solref_timeconst:
        m.geom_solref[:, 0] = setup.solref_timeconst
    if setup.friction:
        m.geom_friction[:, 0] = setup.friction
    m.body_mass[:] *= setup.mass_scale
    m.body_inertia[:] *= setup.mass_scale
    pd = layout["pd"]
    kp, kd = np.asarray(pd["kp"]), np.asarray(pd["kd"])
    _set_pd_gains(m, kp, kd)
    eff = np.asarray(pd["effort_limit_nm"]) * setup.motor_strength
    m.actuator_forcerange[:] = np.stack([-eff, eff], axis=1)
    return m, substeps


def _set_pd_gains(m: mujoco.MjModel, kp: Array, kd: Array) -> None:
    """kp, kd into the model's actuators: position servos (gain, bias) or DC motors (the
    on-board controller's gains, gainprm 4 and 6: hmimic.sim.actuators, restated here so the
    runner stays standalone)."""
    dc = m.actuator_gaintype == int(mujoco.mjtGain.mjGAIN_DCMOTOR)
    m.actuator_gainprm[dc, 4], m.actuator_gainprm[dc, 6] = kp[dc], kd[dc]
    pos = ~dc
    m.actuator_gainprm[pos, 0] = kp[pos]
    m.actuator_biasprm[pos, 1], m.actuator_biasprm[pos, 2] = -kp[pos], -kd[pos]


def _rotate_inverse(q: Array, v: Array) -> Array:
    w, u = q[0], -q[1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def measurements(d: mujoco.MjData, command: Array, last_target: Array,
                 gait_period_s: float | None = None, gait_phase: float | None = None
                 ) -> dict[str, Array]:
    """What the robot measures, by the observation field names of policy.json; with a gait
    period also the gait clock, on the simulation's time since the reset; with a phase (a
    clock that follows the command, `Cadence`) the clock of that phase."""
    gravity = _rotate_inverse(d.qpos[3:7], np.array([0.0, 0.0, -1.0]))
    out = {"base_ang_vel_base_rad_s": d.qvel[3:6], "command_vx_vy_m_s_yaw_rad_s": command,
           "projected_gravity_base": gravity, "joint_pos_rad": d.qpos[7:],
           "joint_vel_rad_s": d.qvel[6:], "last_action_rad": last_target}
    if gait_period_s is not None or gait_phase is not None:
        angle = 2.0 * np.pi * (gait_phase if gait_phase is not None
                               else np.mod(d.time / gait_period_s, 1.0))
        out["gait_clock_sin_cos"] = np.array([np.sin(angle), np.cos(angle)])
    return out


def observe(d: mujoco.MjData, command: Array, last_target: Array,
            fields: list[dict[str, Any]], gait_period_s: float | None = None,
            gait_phase: float | None = None) -> Array:
    """The observation assembled as policy.json's fields say (order, size, scale)."""
    m = measurements(d, command, last_target, gait_period_s, gait_phase)
    parts = []
    for f in fields:
        if f["name"] not in m:
            raise KeyError(f"policy.json: observation field {f['name']!r} is not measured here")
        v = np.asarray(m[f["name"]], dtype=np.float64)
        if v.shape[-1] != f["size"]:
            raise ValueError(f"policy.json: field {f['name']!r} has size {f['size']}, "
                             f"measured {v.shape[-1]}")
        parts.append(f.get("scale", 1.0) * v)
    return np.concatenate(parts)


def clock_period(layout: dict[str, Any]) -> float | None:
    """The gait clock's period [s] of a policy.json (None: a policy without a clock)."""
    clock = layout.get("gait_clock")
    return None if clock is None or "period_s" not in clock else float(clock["period_s"])


class Cadence:
    """policy.json's clock that follows the command (its `gait_clock.rule`), one phase per
    episode; written here from the rule, not taken from the env (an independent check)."""

    def __init__(self, layout: dict[str, Any], n: int, dt_s: float):
        clock = layout.get("gait_clock") or {}
        rows = np.asarray(clock.get("cadence", np.zeros((0, 3))), dtype=float)
        self.on = len(rows) > 0
        self.speed, self.cycle = rows[:, 0], rows[:, 1]
        self.min_speed = float(clock.get("min_speed_m_s", 0.0))
        self.dt_s, self.phase = dt_s, np.zeros(n)

    def at(self, i: int) -> float | None:
        return float(self.phase[i]) if self.on else None

    def advance(self, commands: Array) -> None:
        if not self.on:
            return
        v = np.hypot(commands[:, 0], commands[:, 1])
        step = self.dt_s / np.interp(v, self.speed, self.cycle)
        self.phase = np.where(v >= self.min_speed, np.mod(self.phase + step, 1.0), self.phase)


class OnnxPolicy:
    def __init__(self, path: str):
        import onnxruntime as ort

        opts = ort.SessionOptions()
        opts.intra_op_num_threads = 1
        self.sess = ort.InferenceSession(path, opts, providers=["CPUExecutionProvider"])

    def __call__(self, obs: Array) -> Array:
        x = np.atleast_2d(obs).astype(np.float32)
        return self.sess.run(None, {"obs": x})[0].astype(np.float64)


def reset(m: mujoco.MjModel, layout: dict[str, Any]) -> mujoco.MjData:
    d = mujoco.MjData(m)
    init = layout["initial_state"]
    d.qpos[:3], d.qpos[3:7] = init["base_pos_m"], init["base_quat_wxyz"]
    d.qpos[7:] = init["stand_q_rad"]
    mujoco.mj_forward(m, d)
    return d


def _noisy_fields(layout: dict[str, Any]) -> NDArray[np.bool_]:
    """The observation entries a sensor measures (noise applies to them only)."""
    noisy = np.zeros(layout["observation"]["size"], dtype=bool)
    for f in layout["observation"]["fields"]:
        if f["name"] not in ("command_vx_vy_m_s_yaw_rad_s", "last_action_rad",
                             "gait_clock_sin_cos"):
            noisy[f["start"]:f["start"] + f["size"]] = True
    return noisy


def _rollout(policy: OnnxPolicy, m: mujoco.MjModel, substeps: int, layout: dict[str, Any],
             setup: Setup, datas: list[mujoco.MjData], command_at: Callable[[int], Array],
             steps: int, rng: np.random.Generator, min_height_m: float,
             on_step: Callable[[int, NDArray[np.bool_]], None] | None = None
             ) -> NDArray[np.bool_]:
    """Step every episode `steps` policy steps under command_at(step) (N, 3); returns alive."""
    fields, period = layout["observation"]["fields"], clock_period(layout)
    cadence = Cadence(layout, len(datas), substeps * m.opt.timestep)
    noisy = _noisy_fields(layout)
    last = np.stack([d.qpos[7:].copy() for d in datas])
    pending: deque[Array] = deque([last.copy()] * setup.latency_steps)
    alive = np.ones(len(datas), dtype=bool)
    for t in range(steps):
        commands = command_at(t)
        obs = np.stack([observe(d, c, lt, fields, period, cadence.at(i))
                        for i, (d, c, lt) in enumerate(zip(datas, commands, last, strict=True))])
        if setup.obs_noise > 0:
            n_obs = rng.normal(0.0, setup.obs_noise, size=obs.shape)
            n_obs[:, ~noisy] = 0.0  # the command, last action and clock are not measured
            obs = obs + n_obs
        target = policy(obs)
        pending.append(target)
        applied = pending.popleft()
        for i, d in enumerate(datas):
            if not alive[i]:
                continue
            d.ctrl[:] = applied[i]
            for _ in range(substeps):
                mujoco.mj_step(m, d)
            if d.qpos[2] < min_height_m or not np.isfinite(d.qpos).all():
                alive[i] = False
        last = applied.copy()
        cadence.advance(commands)
        if on_step is not None:
            on_step(t, alive)
    return alive


def _fall_height(layout: dict[str, Any], min_height_m: float | None) -> float:
    if min_height_m is not None:
        return min_height_m
    return float(layout.get("termination", {}).get("min_base_height_m", 0.5))  # policy.json v3


def run_episodes(policy: OnnxPolicy, mjcf_xml: str, layout: dict[str, Any], setup: Setup,
                 commands: Array, seconds: float, seed: int = 0,
                 min_height_m: float | None = None
                 ) -> dict[str, Any]:
    """One episode per command row (batched through the policy): survival and tracking."""
    m, substeps = build_model(mjcf_xml, layout, setup)
    datas = [reset(m, layout) for _ in commands]
    steps = int(round(seconds * layout["policy_hz"]))
    x0 = np.stack([d.qpos[:2].copy() for d in datas])
    alive = _rollout(policy, m, substeps, layout, setup, datas, lambda t: commands, steps,
                     np.random.default_rng(seed), _fall_height(layout, min_height_m))
    dist = np.stack([d.qpos[:2] for d in datas]) - x0
    speed = dist[:, 0] / seconds
    return {"setup": setup.name, "survival": float(alive.mean()),
            "speed_x_m_s": speed.tolist(), "command_m_s": commands[:, 0].tolist(),
            "tracking_error_m_s": float(np.mean(np.abs(speed - commands[:, 0])[alive]))
            if alive.any() else float("nan"), "substeps": substeps,
            "timestep_s": float(m.opt.timestep)}


def run_sweep(policy: OnnxPolicy, mjcf_xml: str, layout: dict[str, Any], setup: Setup,
              v_max: float, accel: float = 0.1, hold_start_s: float = 2.0,
              hold_top_s: float = 3.0, seed: int = 0, min_height_m: float | None = None
              ) -> dict[str, Any]:
    """One episode: forward command 0 for hold_start_s, up to v_max at `accel`, held
    hold_top_s. Survival, the command reached at a fall, and the base's speed along its
    heading per step (from its positions) for binning."""
    m, substeps = build_model(mjcf_xml, layout, setup)
    d = reset(m, layout)
    hz = layout["policy_hz"]
    steps = int(round((hold_start_s + v_max / accel + hold_top_s) * hz))
    vx = np.clip((np.arange(steps) / hz - hold_start_s) * accel, 0.0, v_max)
    pos, yaw, fell = np.zeros((steps, 2)), np.zeros(steps), [-1]

    def log(t: int, alive: NDArray[np.bool_]) -> None:
        w, x, y, z = d.qpos[3:7]  # (w, x, y, z): the base's yaw, its heading
        pos[t], yaw[t] = d.qpos[:2], np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        if not alive[0] and fell[0] < 0:
            fell[0] = t
    alive = _rollout(policy, m, substeps, layout, setup, [d],
                     lambda t: np.array([[vx[t], 0.0, 0.0]]), steps,
                     np.random.default_rng(seed), _fall_height(layout, min_height_m), log)
    vel: Array = np.asarray(np.gradient(pos, 1.0 / hz, axis=0))
    along = vel[:, 0] * np.cos(yaw) + vel[:, 1] * np.sin(yaw)
    return {"setup": setup.name, "survived": bool(alive[0]), "fell_at_step": fell[0],
            "command_at_fall_m_s": float(vx[fell[0]]) if fell[0] >= 0 else float("nan"),
            "command_m_s": vx, "speed_heading_m_s": along}


def standard_setups() -> list[Setup]:
    """The sim-to-sim table: training physics, then each change on its own."""
    return [Setup(), Setup("timestep 2 ms", timestep_s=0.002),
            Setup("timestep 1 ms", timestep_s=0.001), Setup("solver CG", solver="CG"),
            Setup("elliptic cone", cone="elliptic"),
            Setup("soft contact (solref 0.05)", solref_timeconst=0.05),
            Setup("friction 0.3", friction=0.3), Setup("friction 2.0", friction=2.0),
            Setup("mass -20%", mass_scale=0.8), Setup("mass +20%", mass_scale=1.2),
            Setup("motor -20%", motor_strength=0.8), Setup("motor +20%", motor_strength=1.2),
            Setup("latency 1 step", latency_steps=1), Setup("latency 2 steps", latency_steps=2),
            Setup("obs noise 0.05", obs_noise=0.05)]


def trace(policy: OnnxPolicy, mjcf_xml: str, layout: dict[str, Any], command: Array,
          steps: int) -> Array:
    """Observations of the first `steps` policy steps under the training physics (tests)."""
    m, substeps = build_model(mjcf_xml, layout, Setup())
    d = reset(m, layout)
    last = d.qpos[7:].copy()
    out = []
    cadence = Cadence(layout, 1, substeps * m.opt.timestep)
    for _ in range(steps):
        obs = observe(d, command, last, layout["observation"]["fields"], clock_period(layout),
                      cadence.at(0))
        cadence.advance(np.atleast_2d(command))
        out.append(obs)
        last = policy(obs)[0]
        d.ctrl[:] = last
        for _ in range(substeps):
            mujoco.mj_step(m, d)
    return np.stack(out)
