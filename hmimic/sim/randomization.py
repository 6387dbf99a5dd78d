"""Domain randomisation of per-environment MuJoCo models, and scripted random pushes.

`randomize_model` draws new physics for one environment's model from the configured ranges
(friction, contact damping, joint friction, masses and inertias, armature, PD gains, motor
strength) around the nominal values; `Pushes` kicks the base at random intervals."""

from __future__ import annotations

import copy
from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.sim.actuators import is_dcmotor, pd_gains, set_pd_gains
from hmimic.sim.env_config import RandomizationConfig

Array = NDArray[np.float64]
NOMINAL_FIELDS = ("geom_friction", "geom_solref", "dof_frictionloss", "body_mass",
                  "body_inertia", "dof_armature", "actuator_gainprm", "actuator_biasprm",
                  "actuator_forcerange")


def nominal_params(model: mujoco.MjModel) -> dict[str, Array]:
    return {k: getattr(model, k).copy() for k in NOMINAL_FIELDS}


def randomize_model(m: mujoco.MjModel, nom: dict[str, Array], rc: RandomizationConfig,
                    rng: np.random.Generator) -> None:
    """Draw new physics for `m` (in place) around the nominal values `nom`."""
    m.geom_friction[:, 0] = nom["geom_friction"][:, 0] * rng.uniform(*rc.friction)
    m.geom_solref[:, 1] = rng.uniform(*rc.restitution_damping_ratio)
    m.dof_frictionloss[6:] = rng.uniform(*rc.joint_friction_nm, size=m.nv - 6)
    s = rng.uniform(*rc.mass_scale, size=m.nbody)
    m.body_mass[:] = nom["body_mass"] * s
    m.body_inertia[:] = nom["body_inertia"] * s[:, None]
    m.dof_armature[6:] = nom["dof_armature"][6:] * rng.uniform(*rc.inertia_scale)
    kp = rng.uniform(*rc.kp_scale, size=m.nu)
    kd = rng.uniform(*rc.kd_scale, size=m.nu)
    if is_dcmotor(m).any():
        m.actuator_gainprm[:] = nom["actuator_gainprm"]
        m.actuator_biasprm[:] = nom["actuator_biasprm"]
        kp0, kd0 = pd_gains(m)
        set_pd_gains(m, kp0 * kp, kd0 * kd)
    else:  # the position law as it always was (bit for bit)
        m.actuator_gainprm[:, 0] = nom["actuator_gainprm"][:, 0] * kp
        m.actuator_biasprm[:, 1] = nom["actuator_biasprm"][:, 1] * kp
        m.actuator_biasprm[:, 2] = nom["actuator_biasprm"][:, 2] * kd
    m.actuator_forcerange[:] = nom["actuator_forcerange"] * rng.uniform(
        *rc.motor_strength, size=(m.nu, 1))


class Pushes:
    """Random horizontal base-velocity kicks every `push_interval_s` (when enabled), each axis
    uniform within the environment's level: `push_velocity_m_s`, or with `push_curriculum` a
    per-environment level that rises after each kick survived (to the next kick or the
    episode's time-out) and falls at each fall, settling where about `push_curriculum_target`
    of the kicks are survived, between 0 and `push_velocity_m_s`."""

    def __init__(self, rc: RandomizationConfig, dt_s: float, n: int):
        self.rc, self.dt = rc, dt_s
        self.next_step = np.full(n, np.inf)  # episode step of each environment's next push
        self.last_dv_world_m_s = np.zeros((n, 2))  # each environment's latest kick (world xy)
        self.level_m_s = np.full(n, rc.push_curriculum_start_m_s if rc.push_curriculum
                                 else rc.push_velocity_m_s)  # max kick per axis
        self.kicked = np.zeros(n, dtype=bool)  # kicked since the episode began

    def schedule(self, rng: np.random.Generator, ids: NDArray[np.intp]) -> None:
        """At reset: the first push of environments `ids`."""
        self.next_step[ids] = (rng.uniform(*self.rc.push_interval_s, size=len(ids)) / self.dt
                               if self.rc.pushes else np.inf)
        self.kicked[ids] = False

    def apply(self, rng: np.random.Generator, steps: NDArray[np.int_],
              kick: Callable[[NDArray[np.intp], Array], None]) -> None:
        """Kick the environments that are due (`kick(ids, dv_world_xy)`), schedule the next."""
        due = steps >= self.next_step
        if not due.any():
            return
        ids = np.flatnonzero(due)
        if self.rc.push_curriculum:
            self._step_level(ids[self.kicked[ids]], up=True)  # survived the kick before
            dv = rng.uniform(-1.0, 1.0, size=(len(ids), 2)) * self.level_m_s[ids, None]
        else:
            v = self.rc.push_velocity_m_s
            dv = rng.uniform(-v, v, size=(len(ids), 2))
        kick(ids, dv)
        self.kicked[ids] = True
        self.last_dv_world_m_s[ids] = dv
        self.next_step[ids] = steps[ids] + rng.uniform(*self.rc.push_interval_s,
                                                       size=len(ids)) / self.dt

    def end_episodes(self, fell: NDArray[np.intp], timed_out: NDArray[np.intp]) -> None:
        """Curriculum bookkeeping before the resets: a fall lowers the level, a time-out
        after a kick raises it (a time-out without one leaves it)."""
        if self.rc.push_curriculum:
            self._step_level(fell, up=False)
            self._step_level(timed_out[self.kicked[timed_out]], up=True)

    def _step_level(self, ids: NDArray[np.intp], up: bool) -> None:
        rc = self.rc
        step = rc.push_curriculum_step_m_s
        if not up:  # E[change] = 0 where a kick is survived with probability target
            step *= -rc.push_curriculum_target / (1.0 - rc.push_curriculum_target)
        self.level_m_s[ids] = np.clip(self.level_m_s[ids] + step, 0.0, rc.push_velocity_m_s)


class VariantPool:
    """K randomised model variants shared by N environments: the rollout touches K models
    instead of N copies. An environment changes variant only at its reset; a variant that no
    environment uses draws new physics before it is handed out again."""

    def __init__(self, model: mujoco.MjModel, n: int, k: int):
        self.variants = [copy.copy(model) for _ in range(k)]
        self.of_env = np.zeros(n, dtype=int)

    def start(self, rng: np.random.Generator, nom: dict[str, Array],
              rc: RandomizationConfig) -> None:
        for m in self.variants:
            randomize_model(m, nom, rc, rng)
        self.of_env[:] = rng.integers(len(self.variants), size=len(self.of_env))

    def reassign(self, rng: np.random.Generator, ids: NDArray[np.intp], nom: dict[str, Array],
                 rc: RandomizationConfig) -> None:
        """Environments `ids` (at their reset) take random variants; unused ones are redrawn."""
        self.of_env[ids] = -1
        used = np.bincount(self.of_env[self.of_env >= 0], minlength=len(self.variants))
        for k in np.flatnonzero(used == 0):
            randomize_model(self.variants[k], nom, rc, rng)
        self.of_env[ids] = rng.integers(len(self.variants), size=len(ids))

    def models(self) -> list[mujoco.MjModel]:
        return [self.variants[k] for k in self.of_env]

    def state(self) -> dict[str, object]:
        return {"of_env": self.of_env.copy(),
                "physics": [{f: getattr(m, f).copy() for f in NOMINAL_FIELDS}
                            for m in self.variants]}

    def load(self, s: dict) -> None:
        self.of_env[:] = s["of_env"]
        for m, phys in zip(self.variants, s["physics"], strict=True):
            for f, v in phys.items():
                getattr(m, f)[:] = v
