"""Stage `bench physics`: the longest physics timestep (fewest substeps per 20 ms policy step)
at which the robot stays stable and what the policy sees is unchanged.

For each (timestep, substeps) with timestep x substeps = the policy period:
- stand 20 s under the training pushes (every 4-8 s, up to 0.5 m/s) with a trained policy:
  survival over `envs` episodes (environment 0 nominal, the others randomised);
- PD tracking of each walk clip with the base held on the clip: joint error, and the peak
  vertical sole force in the 0.1 s after each heel strike (contact onset above 20 N);
- env policy steps/s.
A candidate holds when survival is not lower than at the reference step, the tracking error
is within 10 % and the heel-strike force within 10 % of the reference's."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pandas as pd

from hmimic.eval.protocols import STANDARD_PUSHES, stand_under_pushes
from hmimic.rl.build import make_env
from hmimic.robot.spec import ResolvedRobot
from hmimic.sim.config import SimConfig
from hmimic.sim.reference import clip_mujoco_state
from hmimic.sim.replay import track
from hmimic.stages._policy import TrainedPolicy, evaluation_env, load_policy
from hmimic.stages._sim import load_reference, load_sim

CANDIDATES = ((0.005, 4), (0.01, 2), (0.02, 1), (0.0025, 8))
FORCE_ONSET_N = 20.0


def _stand_survival(tp: TrainedPolicy, model: mujoco.MjModel, sim: SimConfig, envs: int,
                    seed: int) -> float:
    env = evaluation_env(tp, envs, seed, model, sim, STANDARD_PUSHES)
    return stand_under_pushes(env, tp.act)["survival"]


def _heel_strikes(force: np.ndarray, dt: float) -> list[float]:
    """Peak force in the 0.1 s after each contact onset (force rising through the threshold)."""
    on = force > FORCE_ONSET_N
    starts = np.flatnonzero(on[1:] & ~on[:-1]) + 1
    w = max(1, int(round(0.1 / dt)))
    return [float(force[s:s + w].max()) for s in starts]


def _tracking(model: mujoco.MjModel, clips: list, fps: float) -> dict[str, float]:
    sid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, n)
           for n in ("l_sole_contact", "r_sole_contact")]
    adr = [int(model.sensor_adr[s]) + 3 for s in sid]  # "found force": force x is the normal
    errs, peaks = [], []
    for c in clips:
        qpos, qvel = clip_mujoco_state(c)
        forces: list[list[float]] = []

        def grab(d: mujoco.MjData, out: list[list[float]] = forces) -> None:
            out.append([abs(d.sensordata[a]) for a in adr])
        rep = track(model, qpos, qvel, fps, True, grab)
        errs.append(rep.joint_err_mean_rad)
        f = np.asarray(forces)
        for k in range(2):
            peaks += _heel_strikes(f[:, k], 1.0 / fps)
    return {"tracking_err_mean_rad": float(np.mean(errs)),
            "heel_strike_force_n": float(np.mean(peaks)) if peaks else float("nan"),
            "heel_strikes": len(peaks)}


def _env_rate(robot: ResolvedRobot, sim: SimConfig, seconds: float = 2.0) -> float:
    from hmimic.sim.env_config import EnvConfig

    cfg = EnvConfig(num_envs=64, nthread=2, sim=sim)
    rm, model, _ = load_sim(robot, sim)
    env = make_env(cfg, rm, model, None, 0)
    env.reset()
    a = np.tile(rm.stand_q(), (64, 1))
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        env.step(a)
        n += 1
    return 64 * n / (time.perf_counter() - t0)


def bench_physics(run: Path, index: Path, robot: ResolvedRobot | None = None,
                  candidates: tuple[tuple[float, int], ...] = CANDIDATES, envs: int = 8,
                  seed: int = 12345, progress=None) -> pd.DataFrame:
    tp = load_policy(run, robot)
    ref = load_reference(index)
    walks = [c for c in ref.clips if c.label == "walk"]
    rows = []
    for dt, sub in candidates:
        sim = tp.cfg.env.sim.model_copy(update={"timestep_s": dt, "substeps": sub})
        _, model, _ = load_sim(tp.resolved, sim)
        row: dict[str, Any] = {"timestep_ms": dt * 1000, "substeps": sub}
        row["stand_push_survival"] = _stand_survival(tp, model, sim, envs, seed)
        row |= _tracking(model, walks, walks[0].fps if walks else 50.0)
        row["env_steps_per_s"] = _env_rate(tp.resolved, sim)
        rows.append(row)
        if progress:
            progress(row)
    df = pd.DataFrame(rows)
    ref_row = df.iloc[0]
    df["holds"] = ((df["stand_push_survival"] >= ref_row["stand_push_survival"])
                   & (df["tracking_err_mean_rad"] <= 1.1 * ref_row["tracking_err_mean_rad"])
                   & ((df["heel_strike_force_n"] - ref_row["heel_strike_force_n"]).abs()
                      <= 0.1 * ref_row["heel_strike_force_n"]))
    return df
