"""Vectorised JAXON environment on CPU MuJoCo, with an explicit batch API.

All environments advance together: one `mujoco.rollout` call per policy step runs `substeps`
physics steps for every environment on a thread pool (the GIL is released). Per-environment
models carry the domain randomisation. A simulation that goes unstable (NaN, huge velocities)
is reset and counted in `info["unstable_resets"]`; it never stops the batch.

The backend is a small seam (`_physics_step`): a GPU backend (MuJoCo Warp) can replace it
behind the same reset/step API.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout
from numpy.typing import NDArray

from hmimic.sim import rewards as R
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.model import SENSORS, stand_qpos
from hmimic.sim.reference import ReferenceMotions
from hmimic.sim.spaces import policy_observation, projected_gravity, quat_rotate, style_features
from hmimic.sim.terrain import terrain_boxes, terrain_height

Array = NDArray[np.float64]
Ids = np.ndarray  # integer indices of environments
STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass
class StepResult:
    obs: Array  # (N, 102)
    style: Array  # (N, 78) style feature after the step
    reward: Array  # (N,) weighted sum of the terms below (style reward added by the trainer)
    terms: dict[str, Array]  # unweighted terms, (N,) each
    done: NDArray[np.bool_]  # terminated (fall) or timed out; those envs were reset
    timeout: NDArray[np.bool_]
    info: dict[str, Any] = field(default_factory=dict)


def _sensor_slices() -> dict[str, slice]:
    out, i = {}, 0
    for name, width in SENSORS:
        out[name] = slice(i, i + width)
        i += width
    return out


class VecEnv:
    def __init__(self, model: mujoco.MjModel, cfg: EnvConfig, stand_q: Array,
                 reference: ReferenceMotions | None = None, seed: int = 0):
        self.cfg, self.model, self.reference = cfg, model, reference
        self.n, self.nu = cfg.num_envs, model.nu
        self.rng = np.random.default_rng(seed)
        self.dt = cfg.sim.timestep_s * cfg.sim.substeps
        self.max_steps = int(round(cfg.episode_length_s / self.dt))
        self.q_lo, self.q_hi = model.jnt_range[1:, 0].copy(), model.jnt_range[1:, 1].copy()
        # one model per environment only when they differ (randomisation): a shared model is
        # faster (bench sim ratio 0.80 with 64 copies, 0.94 shared) and uses less memory
        self.models = ([copy.copy(model) for _ in range(self.n)]
                       if cfg.randomization.enabled else [model] * self.n)
        self._nominal = {k: getattr(model, k).copy() for k in (
            "geom_friction", "geom_solref", "dof_frictionloss", "body_mass", "body_inertia",
            "dof_armature", "actuator_gainprm", "actuator_biasprm", "actuator_forcerange")}
        self.datas = [mujoco.MjData(model) for _ in range(max(cfg.nthread, 1))]
        self.runner = rollout.Rollout(nthread=cfg.nthread)
        self.nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        self.sens = _sensor_slices()
        self.terrain_boxes = terrain_boxes(model)
        self._stand_state = self._make_stand_state(stand_q)
        self.state = np.tile(self._stand_state, (self.n, 1))
        self._out_state = np.zeros((self.n, cfg.sim.substeps, self.nstate))
        self._out_sens = np.zeros((self.n, cfg.sim.substeps, model.nsensordata))
        self.sensordata = np.zeros((self.n, model.nsensordata))
        self._ctrl = np.zeros((self.n, cfg.sim.substeps, model.nu))
        self._alloc_buffers()
        if cfg.randomization.enabled:
            self.randomize(np.arange(self.n))

    # ------------------------------------------------------------------ state helpers
    def _make_stand_state(self, stand_q: Array) -> Array:
        d = mujoco.MjData(self.model)
        d.qpos[:] = stand_qpos(self.model, stand_q)
        state = np.empty(self.nstate)
        mujoco.mj_getState(self.model, d, state, STATE_SPEC)
        return state

    @property
    def qpos(self) -> Array:
        return self.state[:, 1:1 + self.model.nq]

    @property
    def qvel(self) -> Array:
        i = 1 + self.model.nq
        return self.state[:, i:i + self.model.nv]

    def base_height(self) -> Array:
        """(N,) base height above the ground directly under it (terrain-aware)."""
        qp = self.qpos
        return qp[:, 2] - terrain_height(self.terrain_boxes, qp[:, :2])

    def kick(self, ids: Ids, dv_world_xy: Array) -> None:
        """Scripted push: add a horizontal base velocity change [m/s] (world frame)."""
        i = 1 + self.model.nq
        self.state[ids, i:i + 2] += dv_world_xy

    def set_state(self, ids: Ids, qpos: Array, qvel: Array) -> None:
        """Put environments `ids` into the given states (time reset, warm start cleared)."""
        s = np.tile(self._stand_state, (len(ids), 1))
        s[:, 1:1 + self.model.nq] = qpos
        s[:, 1 + self.model.nq:1 + self.model.nq + self.model.nv] = qvel
        self.state[ids] = s
        self._forward_sensors(ids)

    def _forward_sensors(self, ids: Ids) -> None:
        d = self.datas[0]
        for i in ids:
            mujoco.mj_setState(self.models[i], d, self.state[i], STATE_SPEC)
            mujoco.mj_forward(self.models[i], d)
            self.sensordata[i] = d.sensordata

    def _alloc_buffers(self) -> None:
        n, nu = self.n, self.nu
        self.action = np.zeros((n, nu))
        self.last_action = np.zeros((n, nu))
        self.last_last_action = np.zeros((n, nu))
        self.last_dq = np.zeros((n, nu))
        self.command = np.zeros((n, 3))
        self.steps = np.zeros(n, dtype=int)
        self.next_push = np.full(n, np.inf)
        self.unstable_resets = 0

    # ------------------------------------------------------------------ randomisation
    def randomize(self, ids: Ids) -> None:
        rc, rng = self.cfg.randomization, self.rng
        nom = self._nominal
        for i in ids:
            m = self.models[i]
            m.geom_friction[:, 0] = nom["geom_friction"][:, 0] * rng.uniform(*rc.friction)
            m.geom_solref[:, 1] = rng.uniform(*rc.restitution_damping_ratio)
            m.dof_frictionloss[6:] = rng.uniform(*rc.joint_friction_nm, size=m.nv - 6)
            s = rng.uniform(*rc.mass_scale, size=m.nbody)
            m.body_mass[:] = nom["body_mass"] * s
            m.body_inertia[:] = nom["body_inertia"] * s[:, None]
            m.dof_armature[6:] = nom["dof_armature"][6:] * rng.uniform(*rc.inertia_scale)
            kp = rng.uniform(*rc.kp_scale, size=m.nu)
            kd = rng.uniform(*rc.kd_scale, size=m.nu)
            m.actuator_gainprm[:, 0] = nom["actuator_gainprm"][:, 0] * kp
            m.actuator_biasprm[:, 1] = nom["actuator_biasprm"][:, 1] * kp
            m.actuator_biasprm[:, 2] = nom["actuator_biasprm"][:, 2] * kd
            m.actuator_forcerange[:] = nom["actuator_forcerange"] * rng.uniform(
                *rc.motor_strength, size=(m.nu, 1))

    # ------------------------------------------------------------------ API
    def reset(self, env_ids: Ids | None = None) -> Array:
        """Reset environments (all by default): RSI or stand pose, new commands."""
        ids = np.arange(self.n) if env_ids is None else np.asarray(env_ids)
        if len(ids) == 0:
            return self.observe()
        use_ref = (self.rng.random(len(ids)) < self.cfg.reference_init_prob
                   if self.reference is not None else np.zeros(len(ids), dtype=np.bool_))
        qpos = np.tile(self._stand_state[1:1 + self.model.nq], (len(ids), 1))
        qvel = np.zeros((len(ids), self.model.nv))
        if use_ref.any() and self.reference is not None:
            rq, rv, _ = self.reference.sample_states(self.rng, int(use_ref.sum()))
            rq[:, :2] = 0.0  # start every episode at the origin
            qpos[use_ref], qvel[use_ref] = rq, rv
        self.set_state(ids, qpos, qvel)
        self.action[ids] = self.last_action[ids] = self.last_last_action[ids] = qpos[:, 7:]
        self.last_dq[ids] = qvel[:, 6:]
        self.steps[ids] = 0
        self._sample_commands(ids)
        rc = self.cfg.randomization
        self.next_push[ids] = (self.rng.uniform(*rc.push_interval_s, size=len(ids)) / self.dt
                               if rc.pushes else np.inf)
        return self.observe()

    def _sample_commands(self, ids: Ids) -> None:
        c = self.cfg.commands
        hi = min(c.lin_vel_x[1], c.max_lin_vel_x)
        self.command[ids, 0] = self.rng.uniform(c.lin_vel_x[0], hi, size=len(ids))
        self.command[ids, 1] = self.rng.uniform(*c.lin_vel_y, size=len(ids))
        self.command[ids, 2] = self.rng.uniform(*c.yaw_rate, size=len(ids))
        if c.stand_prob > 0:
            stand = ids[self.rng.random(len(ids)) < c.stand_prob]
            self.command[stand] = 0.0

    def observe(self) -> Array:
        """(N, 102) actor/critic observation of the current state."""
        qp, qv = self.qpos, self.qvel
        return policy_observation(qv[:, 3:6], self.command, projected_gravity(qp[:, 3:7]),
                                  qp[:, 7:], qv[:, 6:], self.action)

    def style(self) -> Array:
        """(N, 78) style features of the current state."""
        qp, qv, s = self.qpos, self.qvel, self.sensordata
        feet = np.concatenate([s[:, self.sens["l_sole_pos_base"]],
                               s[:, self.sens["r_sole_pos_base"]]], axis=1)
        return style_features(self.base_height(), s[:, self.sens["base_lin_vel_local"]], qv[:, 3:6],
                              projected_gravity(qp[:, 3:7]), qp[:, 7:], qv[:, 6:], feet)

    def _physics_step(self, ctrl: Array) -> None:
        self._ctrl[:] = ctrl[:, None, :]  # zero-order hold over the substeps
        self.runner.rollout(self.models, self.datas, self.state, self._ctrl,
                            nstep=self.cfg.sim.substeps, state=self._out_state,
                            sensordata=self._out_sens, skip_checks=True)
        self.state = self._out_state[:, -1].copy()
        self.sensordata = self._out_sens[:, -1].copy()

    def step(self, action: Array) -> StepResult:
        """Apply target joint positions (clipped to the joint limits) for one policy step."""
        self.last_last_action, self.last_action = self.last_action, self.action
        self.action = np.clip(np.asarray(action, dtype=np.float64), self.q_lo, self.q_hi)
        self._push()
        t_before = self.state[:, 0].copy()
        self._physics_step(self.action)
        self.steps += 1
        # MuJoCo resets a diverging simulation itself (time restarts at 0): count that too
        unstable = (~np.isfinite(self.state).all(axis=1)
                    | (np.abs(self.qvel).max(axis=1) > self.cfg.max_joint_vel_rad_s)
                    | (self.state[:, 0] < t_before + 0.5 * self.dt))
        self.state[unstable] = self._stand_state  # sanitise before any maths
        terms, fell = self._rewards(unstable)
        w = self.cfg.rewards
        reward = (w.mu_vel * (terms["vel_lin"] + terms["vel_yaw"]) + w.action_rate *
                  terms["action_rate"] + w.action_jerk * terms["action_jerk"] + w.torque *
                  terms["torque"] + w.joint_acceleration * terms["joint_acc"] +
                  w.termination * terms["termination"])
        style = self.style()
        timeout = self.steps >= self.max_steps
        done = fell | timeout | unstable
        self.last_dq = self.qvel[:, 6:].copy()
        self._resample_due()
        info = {"unstable": int(unstable.sum()), "fell": int(fell.sum())}
        self.unstable_resets += int(unstable.sum())
        if done.any():
            self.reset(np.flatnonzero(done))
        return StepResult(self.observe(), style, reward, terms, done, timeout & ~fell, info)

    def _rewards(self, unstable: NDArray[np.bool_]) -> tuple[dict[str, Array], NDArray[np.bool_]]:
        w, qp, qv, s = self.cfg.rewards, self.qpos, self.qvel, self.sensordata
        quat = qp[:, 3:7]
        lin_local = s[:, self.sens["base_lin_vel_local"]]
        yaw_rate = quat_rotate(quat, qv[:, 3:6])[:, 2]
        lin, yaw = R.velocity_tracking(self.command[:, :2], lin_local[:, :2], self.command[:, 2],
                                       yaw_rate, w.beta_lin, w.beta_yaw, w.lambda_lin,
                                       w.lambda_yaw, w.min_command)
        kp = self.model.actuator_gainprm[:, 0]
        kd = -self.model.actuator_biasprm[:, 2]
        tau = R.pd_torque(self.action, qp[:, 7:], qv[:, 6:], kp, kd,
                          self.model.actuator_forcerange[:, 1])
        sole_contacts = (s[:, self.sens["l_sole_contact"]][:, 0]
                         + s[:, self.sens["r_sole_contact"]][:, 0])
        others = s[:, self.sens["floor_contacts_all"]][:, 0] - sole_contacts
        fell = R.fallen(self.base_height(), self.cfg.min_base_height_m, others) & ~unstable
        terms = {"vel_lin": lin, "vel_yaw": yaw,
                 "action_rate": R.action_rate(self.action, self.last_action),
                 "action_jerk": R.action_jerk(self.action, self.last_action,
                                              self.last_last_action),
                 "torque": R.torque(tau), "joint_acc": R.joint_acceleration(qv[:, 6:],
                                                                            self.last_dq, self.dt),
                 "termination": fell.astype(np.float64)}
        return terms, fell

    _STATE_KEYS = ("state", "sensordata", "action", "last_action", "last_last_action",
                   "last_dq", "command", "steps", "next_push", "unstable_resets")

    def get_state(self) -> dict[str, Any]:
        """Everything needed to continue exactly: physics states, buffers, counters, RNG."""
        out = {k: copy.deepcopy(getattr(self, k)) for k in self._STATE_KEYS}
        out["rng"] = self.rng.bit_generator.state
        return out

    def set_full_state(self, s: dict[str, Any]) -> None:
        for k in self._STATE_KEYS:
            setattr(self, k, copy.deepcopy(s[k]))
        self.rng.bit_generator.state = s["rng"]

    def _push(self) -> None:
        due = self.steps >= self.next_push
        if not due.any():
            return
        rc = self.cfg.randomization
        kick = self.rng.uniform(-rc.push_velocity_m_s, rc.push_velocity_m_s, size=(due.sum(), 2))
        self.kick(np.flatnonzero(due), kick)
        self.next_push[due] = self.steps[due] + self.rng.uniform(
            *rc.push_interval_s, size=due.sum()) / self.dt

    def _resample_due(self) -> None:
        every = int(round(self.cfg.commands.resample_s / self.dt))
        due = np.flatnonzero((self.steps % every == 0) & (self.steps > 0))
        if len(due):
            self._sample_commands(due)


