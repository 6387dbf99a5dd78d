"""Vectorised humanoid environment with an explicit batch API (reset / step / observe / style).

The env composes small parts: the physics backend (hmimic.sim.backend: one thread-pooled MuJoCo
`rollout` per policy step on CPU), commands (sim.commands), domain randomisation drawn anew for
each episode and pushes (sim.randomization), reference-state initialisation (sim.reference),
reward terms run by name in one loop (sim.reward_terms; weighted and summed by sim.rewards),
terminations (sim.terminations), and the observation and style specs (sim.spaces). A
simulation that goes unstable (NaN, huge velocities) is reset and counted in
`info["unstable"]`; it never stops the batch.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.sim import gait, support
from hmimic.sim import rewards as R
from hmimic.sim.actuators import delivered_torque, is_dcmotor
from hmimic.sim.backend import STATE_SPEC, make_backend
from hmimic.sim.commands import COMMAND_TERMS, CommandRamp, CommandSampler
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.events import EpisodeEnds, run_events
from hmimic.sim.model import SENSORS, sole_geoms, stand_qpos
from hmimic.sim.obs_terms import (
    KinematicState,
    PolicyState,
    observe_terms,
    policy_spec,
    style_spec,
    style_terms,
)
from hmimic.sim.randomization import Pushes, VariantPool, nominal_params, randomize_model
from hmimic.sim.reference import ReferenceMotions, initial_states
from hmimic.sim.reward_terms import Signals, compute_terms, reward_weights
from hmimic.sim.spaces import projected_gravity, quat_rotate
from hmimic.sim.terminations import any_of, terminations, unstable
from hmimic.sim.terrain import terrain_boxes, terrain_height

__all__ = ["STATE_SPEC", "StepResult", "VecEnv"]

Array = NDArray[np.float64]
Ids = np.ndarray  # integer indices of environments


@dataclass
class StepResult:
    obs: Array  # (N, policy_spec size)
    style: Array  # (N, style_spec size) style feature after the step
    reward: Array  # (N,) the env's terms composed with the weights table (no style term)
    terms: dict[str, Array]  # unweighted terms, (N,) each
    done: NDArray[np.bool_]  # terminated (fall) or timed out; those envs were reset
    timeout: NDArray[np.bool_]
    info: dict[str, Any] = field(default_factory=dict)
    final_obs: Array | None = None  # (N, obs) observation before the reset of done envs


def _command_sampler(cfg: EnvConfig, dt_s: float,
                     reference: ReferenceMotions | None) -> CommandSampler:
    """Commands; in reference mode from the reference's labels and measured speeds."""
    if not COMMAND_TERMS[cfg.commands.mode].labelled or reference is None:
        return CommandSampler(cfg.commands, dt_s)
    ranges = {lbl: reference.label_speed_range(lbl) for lbl in reference.labels}
    ranges |= {k: v for k, v in (cfg.commands.label_speed_m_s or {}).items() if k in ranges}
    return CommandSampler(cfg.commands, dt_s, reference.labels, reference.label_p, ranges)


def _sensor_slices() -> dict[str, slice]:
    out, i = {}, 0
    for name, width in SENSORS:
        out[name] = slice(i, i + width)
        i += width
    return out


class VecEnv:
    def __init__(self, model: mujoco.MjModel, cfg: EnvConfig, stand_q: Array,
                 reference: ReferenceMotions | None = None, seed: int = 0,
                 termination_height_m: float = 0.5):
        self.cfg, self.model, self.reference = cfg, model, reference
        self.n, self.nu = cfg.num_envs, model.nu
        self.rng = np.random.default_rng(seed)
        self.dt = cfg.sim.timestep_s * cfg.sim.substeps
        self.max_steps = int(round(cfg.episode_length_s / self.dt))
        self.min_height_m = (cfg.min_base_height_m if cfg.min_base_height_m is not None
                             else termination_height_m)
        self.q_lo, self.q_hi = model.jnt_range[1:, 0].copy(), model.jnt_range[1:, 1].copy()
        self.obs_spec = policy_spec(self.nu, cfg.gait.nominal_period_s, cfg.observations)
        self.style_spec = style_spec(self.nu, cfg.style_features)
        # one model per environment only when they differ (randomisation): a shared model is
        # faster (bench sim ratio 0.80 with 64 copies, 0.94 shared) and uses less memory
        self.nominal = nominal_params(model)
        self._dcmotor = bool(is_dcmotor(model).any())
        self.pool = VariantPool(model, self.n, cfg.randomization.pool_size) \
            if cfg.randomization.enabled and cfg.randomization.pool_size else None
        self.models = ([copy.copy(model) for _ in range(self.n)]
                       if cfg.randomization.enabled and self.pool is None else [model] * self.n)
        self.backend = make_backend(cfg.backend, model, self.n, cfg.sim.substeps, cfg.nthread,
                                    cfg.device, per_env_models=cfg.randomization.enabled)
        self.nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        self.sens = _sensor_slices()
        self.terrain_boxes = terrain_boxes(model)
        self.commands = _command_sampler(cfg, self.dt, reference)
        self.pushes = Pushes(cfg.randomization, self.dt, self.n)
        self.weights = reward_weights(cfg.rewards, with_style=False)
        self._stand_state = self._make_stand_state(stand_q)
        self.sole_rect = self._sole_rectangles()  # (2, 4, 2) footprints in the sole frames
        self.state = np.tile(self._stand_state, (self.n, 1))
        self.sensordata = np.zeros((self.n, model.nsensordata))
        self._alloc_buffers()
        run_events(self, "startup")

    # ------------------------------------------------------------------ state helpers
    def _make_stand_state(self, stand_q: Array) -> Array:
        d = mujoco.MjData(self.model)
        d.qpos[:] = stand_qpos(self.model, stand_q)
        state = np.empty(self.nstate)
        mujoco.mj_getState(self.model, d, state, STATE_SPEC)
        return state

    def _sole_rectangles(self) -> Array:
        m = self.model
        l_site, r_site = (int(m.sensor_objid[mujoco.mj_name2id(
            m, mujoco.mjtObj.mjOBJ_SENSOR, f"{f}_sole_pos_world")]) for f in ("l", "r"))
        return support.sole_rectangles(m, self._stand_state[1:1 + m.nq], (l_site, r_site),
                                       sole_geoms(m))

    def capture_excursion(self, contact: NDArray[np.bool_]) -> Array:
        """(N,) distance [m] of the capture point outside the support of the soles in
        `contact` (N, 2), from the CoM and sole sensors (hmimic.sim.support)."""
        s = self.sensordata
        com = s[:, self.sens["com_pos_world"]]
        soles = self.sole_pos_world()
        support_soles = contact | ~contact.any(axis=1, keepdims=True)  # excursion_m's rule
        height = com[:, 2] - np.where(support_soles, soles[:, :, 2], np.inf).min(axis=1)
        xi = support.capture_point_xy(com, s[:, self.sens["com_lin_vel_world"]], height)
        axes = np.stack([s[:, self.sens[f"{f}_sole_xaxis_world"]] for f in ("l", "r")], axis=1)
        corners = support.footprint_world(soles[:, :, :2], axes, self.sole_rect)
        return support.excursion_m(xi, corners, contact)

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
        for i in ids:
            self.sensordata[i] = self.backend.forward(self.models[i], self.state[i])

    def _alloc_buffers(self) -> None:
        n, nu = self.n, self.nu
        self.action = np.zeros((n, nu))
        self.last_action = np.zeros((n, nu))
        self.last_last_action = np.zeros((n, nu))
        self.last_dq = np.zeros((n, nu))
        self.command = np.zeros((n, 3))
        # index into reference.labels of the label each command was drawn for (reference mode)
        self.command_label = np.zeros(n, dtype=np.intp)
        self.ramp = CommandRamp(self.cfg.commands, n, self.dt)
        self.steps = np.zeros(n, dtype=int)
        self.air_time = np.zeros((n, 2))  # s since each sole (left, right) last touched
        self.yaw_rate_filtered = np.zeros(n)  # what r^V's heading term tracks [rad/s]
        self.last_sole_xy = np.zeros((n, 2, 2))  # world x, y of each sole at the last step [m]
        self.gait_phase = np.zeros(n)  # the left foot's phase of a cadence clock (sim.gait)
        self.unstable_resets = 0

    def randomize(self, ids: Ids) -> None:
        """New physics for environments `ids`, drawn from the randomisation ranges."""
        for i in ids:
            randomize_model(self.models[i], self.nominal, self.cfg.randomization, self.rng)
        self.models_changed()

    def models_changed(self) -> None:
        """After any change to `models` (their fields, or which model an environment uses):
        the backend takes them over before its next step."""
        self.backend.models_changed()

    # ------------------------------------------------------------------ API
    def reset(self, env_ids: Ids | None = None) -> Array:
        """Reset environments (all by default): RSI or stand pose, new commands and pushes."""
        ids = np.arange(self.n) if env_ids is None else np.asarray(env_ids)
        if len(ids) == 0:
            return self.observe()
        stand = self._stand_state[1:1 + self.model.nq]
        labels = None
        if self.commands.term.labelled:  # the command's label picks the RSI frame
            labels = self.commands.sample(self.rng, self.command, ids)
        qpos, qvel = initial_states(self.rng, len(ids), stand, self.model.nv, self.reference,
                                    self.cfg.reference_init_prob, labels)
        self.set_state(ids, qpos, qvel)
        self.action[ids] = self.last_action[ids] = self.last_last_action[ids] = qpos[:, 7:]
        self.last_dq[ids] = qvel[:, 6:]
        self.steps[ids] = 0
        self.gait_phase[ids] = 0.0
        self.air_time[ids] = 0.0
        self.last_sole_xy[ids] = self.sole_pos_world()[ids, :, :2]
        if labels is None:
            self.commands.sample(self.rng, self.command, ids)
        else:
            self.command_label[ids] = labels
        # a ramp starts from 0 where the robot starts at rest (the stand pose), else from the
        # drawn speed itself (no ramp: a reference-initialised robot already moves at it)
        at_rest = np.all(qvel == 0.0, axis=1)
        self.ramp.start(self.rng, self.command, ids, np.where(at_rest, 0.0, self.command[ids, 0]))
        run_events(self, "reset", ids)
        return self.observe()

    def observe(self) -> Array:
        """(N, obs) actor/critic observation of the current state: the listed terms
        (env.observations, hmimic.sim.obs_terms) in order."""
        qp, qv, period = self.qpos, self.qvel, self.cfg.gait.clock_period_s
        phase = self.gait_phase if self.cfg.gait.cadence is not None else None
        state = PolicyState(qv[:, 3:6], self.command, projected_gravity(qp[:, 3:7]), qp[:, 7:],
                            qv[:, 6:], self.action,
                            None if period is None else self.steps * self.dt, period, phase)
        return observe_terms(self.obs_spec, state)

    def style(self) -> Array:
        """(N, style) style features of the current state (env.style_features)."""
        qp, qv, s = self.qpos, self.qvel, self.sensordata
        feet = np.concatenate([s[:, self.sens["l_sole_pos_base"]],
                               s[:, self.sens["r_sole_pos_base"]]], axis=1)
        state = KinematicState(self.base_height(), s[:, self.sens["base_lin_vel_local"]],
                               qv[:, 3:6], projected_gravity(qp[:, 3:7]), qp[:, 7:], qv[:, 6:],
                               feet)
        return style_terms(self.style_spec, state)

    def sole_pos_world(self) -> Array:
        """(N, 2, 3) world position of the left and right sole sites [m], at the sensors'
        time (as the sole contacts)."""
        s = self.sensordata
        return np.stack([s[:, self.sens[f"{side}_sole_pos_world"]] for side in ("l", "r")],
                        axis=1)

    def step(self, action: Array) -> StepResult:
        """Apply target joint positions (clipped to the joint limits) for one policy step."""
        self.last_last_action, self.last_action = self.last_action, self.action
        self.action = np.clip(np.asarray(action, dtype=np.float64), self.q_lo, self.q_hi)
        run_events(self, "step")
        t_before = self.state[:, 0].copy()
        self.state, self.sensordata = self.backend.step(self.models, self.state, self.action)
        self.steps += 1
        self._advance_clock()
        bad = unstable(self.state, self.qvel, t_before, self.dt, self.cfg.max_joint_vel_rad_s)
        self.state[bad] = self._stand_state  # sanitise before any maths
        terms, sig = self._terms(bad)
        fell = sig.fell
        reward = R.compose(terms, self.weights)
        style = self.style()
        timeout = self.steps >= self.max_steps
        done = fell | timeout | bad
        self.last_dq = self.qvel[:, 6:].copy()
        self._next_commands()
        info = {"unstable": int(bad.sum()), "fell": int(fell.sum())} | {
            f"fell/{k}": int(v.sum()) for k, v in sig.fell_by.items()}
        self.unstable_resets += int(bad.sum())
        final_obs = self.observe()
        obs = final_obs
        if done.any():  # only then does the observation after the reset differ
            ends = EpisodeEnds(np.flatnonzero(fell & ~bad),
                               np.flatnonzero(timeout & ~fell & ~bad), np.flatnonzero(done))
            run_events(self, "episode_end", ends)
            self.reset(ends.done)
            obs = self.observe()
        return StepResult(obs, style, reward, terms, done, timeout & ~fell, info, final_obs)

    def _advance_clock(self) -> None:
        """A cadence clock's phase one step on, at the speed commanded during the step."""
        rows = self.cfg.gait.cadence
        if rows is not None:
            self.gait_phase = gait.advance(self.gait_phase,
                                           np.linalg.norm(self.command[:, :2], axis=1), self.dt,
                                           rows, self.cfg.rewards.min_command)

    def _next_commands(self) -> None:
        """The command of the next step: ramps under way advance, due resamples draw anew (a
        ramp then starts from the command the robot was following)."""
        self.ramp.advance(self.command)
        before_m_s = self.command[:, 0].copy()
        due, labels = self.commands.resample_due(self.rng, self.command, self.steps)
        if labels is not None:
            self.command_label[due] = labels
        if len(due):
            self.ramp.start(self.rng, self.command, due, before_m_s[due])

    def applied_torque(self) -> Array:
        """(N, nu) the actuators' torque [N m] for the current targets at the current state."""
        return self._torque(self.qpos[:, 7:], self.qvel[:, 6:])

    def _torque(self, q: Array, qv: Array) -> Array:
        """The actuators' torque for the current targets (the nominal model's law and gains)."""
        if self._dcmotor:
            return delivered_torque(self.model, self.action, q, qv)
        return R.pd_torque(self.action, q, qv, self.model.actuator_gainprm[:, 0],
                           -self.model.actuator_biasprm[:, 2], self.model.actuator_forcerange[:, 1])

    def _terms(self, bad: NDArray[np.bool_]) -> tuple[dict[str, Array], Signals]:
        """The registered reward terms of this step (hmimic.sim.reward_terms), run in one loop
        over the signals measured once here (who fell among them)."""
        sig = self._signals(bad)
        terms = compute_terms(self, sig)
        self.air_time[sig.contact] = 0.0  # a touching sole's swing clock restarts
        return terms, sig

    def _signals(self, bad: NDArray[np.bool_]) -> Signals:
        """The step's shared measurements; advances the yaw-rate filter, the soles' swing
        clocks and their last positions."""
        w, qp, qv, s = self.cfg.rewards, self.qpos, self.qvel, self.sensordata
        yaw_rate = self._tracked_yaw_rate(quat_rotate(qp[:, 3:7], qv[:, 3:6])[:, 2],
                                          w.yaw_rate_filter_s)
        tau = self._torque(qp[:, 7:], qv[:, 6:])
        soles = np.stack([s[:, self.sens["l_sole_contact"]][:, 0],
                          s[:, self.sens["r_sole_contact"]][:, 0]], axis=1)  # contact counts
        others = s[:, self.sens["floor_contacts_all"]][:, 0] - soles.sum(axis=1)
        fell_by = {k: v & ~bad for k, v in terminations(
            self.cfg.terminations, self.base_height(), self.min_height_m, others).items()}
        fell = any_of(fell_by, self.n)
        contact = soles > 0
        touchdown = contact & (self.air_time > 0.0)
        self.air_time += self.dt
        soles_world = self.sole_pos_world()
        sole_xy = soles_world[:, :, :2]
        sole_vel = (sole_xy - self.last_sole_xy) / self.dt
        self.last_sole_xy = sole_xy
        return Signals(bad=bad, fell=fell, fell_by=fell_by, contact=contact,
                       soles_world=soles_world, sole_vel_world_xy=sole_vel,
                       lin_vel_local=s[:, self.sens["base_lin_vel_local"]], yaw_rate=yaw_rate,
                       tau=tau,
                       air_time_s=self.air_time.copy(), touchdown=touchdown)

    def _tracked_yaw_rate(self, yaw_rate: Array, tau_s: float) -> Array:
        """(N,) the yaw rate r^V scores: low-passed with time constant tau_s, the filter
        starting from the first step of each episode."""
        first = self.steps == 1
        self.yaw_rate_filtered[first] = yaw_rate[first]
        self.yaw_rate_filtered = R.low_pass(self.yaw_rate_filtered, yaw_rate, self.dt, tau_s)
        return self.yaw_rate_filtered

    _STATE_KEYS = ("state", "sensordata", "action", "last_action", "last_last_action",
                   "last_dq", "command", "command_label", "steps", "unstable_resets", "air_time",
                   "yaw_rate_filtered", "last_sole_xy", "gait_phase")

    def get_state(self) -> dict[str, Any]:
        """Everything needed to continue exactly: physics states, buffers, counters, RNG and
        each environment's randomised physics."""
        out = {k: copy.deepcopy(getattr(self, k)) for k in self._STATE_KEYS}
        out["next_push"] = self.pushes.next_step.copy()
        out["push_level"] = (self.pushes.level_m_s.copy(), self.pushes.kicked.copy())
        out["ramp"] = (self.ramp.target_m_s.copy(), self.ramp.rate_m_s2.copy())
        out["rng"] = self.rng.bit_generator.state
        if self.pool is not None:
            out["pool"] = self.pool.state()
        elif self.cfg.randomization.enabled:
            out["physics"] = [{k: getattr(m, k).copy() for k in self.nominal}
                              for m in self.models]
        return out

    def set_full_state(self, s: dict[str, Any]) -> None:
        for k in self._STATE_KEYS:
            if k in s:  # states saved before a key existed keep its fresh value
                setattr(self, k, copy.deepcopy(s[k]))
        self.pushes.next_step = s["next_push"].copy()
        if "push_level" in s:  # states saved before the push curriculum: levels as built
            self.pushes.level_m_s, self.pushes.kicked = (a.copy() for a in s["push_level"])
        if "ramp" in s:  # states saved before command ramps existed: none under way
            self.ramp.target_m_s, self.ramp.rate_m_s2 = (a.copy() for a in s["ramp"])
        self.rng.bit_generator.state = s["rng"]
        for m, phys in zip(self.models, s.get("physics") or [], strict=False):
            for k, v in phys.items():
                getattr(m, k)[:] = v
        if self.pool is not None and "pool" in s:
            self.pool.load(s["pool"])
            self.models = self.pool.models()
        self.models_changed()
