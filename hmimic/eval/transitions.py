"""Issue 39's transition protocols: the sweep up and back down, and commands changed in steps.

- `sweep_up_down`: forward command 0 for 2 s, up to v_max at `accel`, held `hold_top_s`, back
  down to 0 at the same rate, then 0 for `hold_end_s`. A table per command bin for each way
  (the force gait rule of hmimic.eval.gait), the mean speed over the top hold, and per
  environment whether and when it stood again: the first moment after the command reached 0
  from which no foot touches down for `still_s` (2 s).
- `step_transitions`: command sequences held for set times (0 -> 1 -> 3 -> 1 -> 0 m/s, each 5 s;
  0 -> 2 -> 0), many randomised episodes: survival, and per segment the speed and gait over its
  last `settled_s` seconds.

Every number comes from the recorded physics (hmimic.eval.rollout)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from hmimic.eval.gait import DEFAULT_RULE, ContactRule, force_contact
from hmimic.eval.protocols import bin_row, sweep_series, window_metrics
from hmimic.eval.rollout import Policy, Recording, Schedule, record
from hmimic.sim.env import VecEnv

Array = NDArray[np.float64]
SEQUENCES: dict[str, tuple[tuple[float, float], ...]] = {
    "0-1-3-1-0": ((0.0, 5.0), (1.0, 5.0), (3.0, 5.0), (1.0, 5.0), (0.0, 5.0)),
    "0-2-0": ((0.0, 5.0), (2.0, 5.0), (0.0, 5.0)),
}


@dataclass(frozen=True)
class UpDown:
    """0 for hold_start_s, up at `accel` to v_max, held hold_top_s, down at `accel`, then 0."""

    v_max: float
    accel: float
    hold_start_s: float = 2.0
    hold_top_s: float = 3.0

    @property
    def top_at_s(self) -> float:
        return self.hold_start_s + self.v_max / self.accel

    @property
    def down_at_s(self) -> float:
        return self.top_at_s + self.hold_top_s

    @property
    def zero_at_s(self) -> float:
        return self.down_at_s + self.v_max / self.accel

    def schedule(self, n: int) -> Schedule:
        def f(t: int, s: float) -> Array:
            v = (np.clip((s - self.hold_start_s) * self.accel, 0.0, self.v_max)
                 if s < self.down_at_s else
                 np.clip(self.v_max - (s - self.down_at_s) * self.accel, 0.0, self.v_max))
            return np.tile([float(v), 0.0, 0.0], (n, 1))
        return f


def _bins(rec: Recording, steps: NDArray[np.intp], cmd: Array, phase: str, v_max: float,
          bin_m_s: float, rule: ContactRule, names: list[str], q_lo: Array, q_hi: Array,
          n: int) -> list[dict[str, Any]]:
    rows = []
    for lo in np.arange(0.0, v_max + 1e-9, bin_m_s):
        sel = steps[(cmd[steps] >= lo - 1e-9) & (cmd[steps] < lo + bin_m_s - 1e-9)]
        if len(sel) < 10:
            continue
        alive = [m for m in (window_metrics(rec, i, int(sel[0]), int(sel[-1]) + 1, rule, names,
                                            q_lo, q_hi) for i in range(n)) if m is not None]
        falls = int(sum((rec.fell_at >= sel[0]) & (rec.fell_at <= sel[-1])))
        rows.append({"phase": phase} | bin_row(lo, bin_m_s, alive, falls, n))
    return rows


def settle_time(touchdowns: NDArray[np.bool_], dt_s: float, still_s: float) -> float:
    """Seconds from the window's start to the first moment from which no touchdown follows for
    `still_s` (NaN if that never happens within the window)."""
    need = int(round(still_s / dt_s))
    td = np.flatnonzero(touchdowns)
    starts = np.concatenate([[0], td + 1])  # stillness can begin at 0 or after a touchdown
    ends = np.concatenate([td, [len(touchdowns)]])
    ok = np.flatnonzero(ends - starts >= need)
    return float(starts[ok[0]] * dt_s) if len(ok) else float("nan")


def _stood_again(rec: Recording, zero_step: int, rule: ContactRule, still_s: float
                 ) -> pd.DataFrame:
    rows = []
    for i in range(rec.alive.shape[1]):
        w = rec.env(i, zero_step)
        if len(w["base_pos_m"]) < rec.steps - zero_step:
            rows.append({"env": i, "fell": True, "settle_s": float("nan")})
            continue
        c = force_contact(w["sole_force_z_n"], rec.dt_s, rule)
        td = (c[1:] & ~c[:-1]).any(axis=1)
        rows.append({"env": i, "fell": False,
                     "settle_s": settle_time(np.concatenate([[False], td]), rec.dt_s, still_s)})
    return pd.DataFrame(rows)


def sweep_up_down(env: VecEnv, policy: Policy, v_max: float, accel: float = 0.1,
                  bin_m_s: float = 0.25, hold_top_s: float = 3.0, hold_end_s: float = 5.0,
                  still_s: float = 2.0, rule: ContactRule = DEFAULT_RULE,
                  joint_names: list[str] | None = None) -> dict[str, Any]:
    names = joint_names or [f"j{k}" for k in range(env.nu)]
    plan = UpDown(v_max, accel, hold_top_s=hold_top_s)
    steps_n = int(round((plan.zero_at_s + hold_end_s) / env.dt))
    rec = record(env, policy, plan.schedule(env.n), steps_n)
    cmd = rec.command[:, 0, 0]
    t = np.arange(steps_n) * env.dt
    up = np.flatnonzero(t < plan.top_at_s)
    top = np.flatnonzero((t >= plan.top_at_s) & (t < plan.down_at_s))
    down = np.flatnonzero((t >= plan.down_at_s) & (t < plan.zero_at_s))
    args = (v_max, bin_m_s, rule, names, env.q_lo, env.q_hi, env.n)
    rows = _bins(rec, up, cmd, "up", *args) + _bins(rec, down, cmd, "down", *args)
    hold = [window_metrics(rec, i, int(top[0]), int(top[-1]) + 1, rule, names, env.q_lo,
                           env.q_hi) for i in range(env.n)]
    hold_alive = [m for m in hold if m is not None]
    stood = _stood_again(rec, int(round(plan.zero_at_s / env.dt)), rule, still_s)
    speed = [m["speed_heading_m_s"] for m in hold_alive]
    return {"table": pd.DataFrame(rows), "recording": rec, "series": sweep_series(rec, rule),
            "hold": {"v_max": v_max, "seconds": hold_top_s, "envs_alive": len(hold_alive),
                     "speed_heading_m_s": float(np.mean(speed)) if speed else float("nan")},
            "stood_again": stood, "falls": int((rec.fell_at >= 0).sum()),
            "schedule_s": {"top_at": plan.top_at_s, "down_at": plan.down_at_s,
                           "zero_at": plan.zero_at_s}}


def sequence_schedule(seq: tuple[tuple[float, float], ...], n: int) -> Schedule:
    ends = np.cumsum([d for _, d in seq])

    def f(t: int, s: float) -> Array:
        k = min(int(np.searchsorted(ends, s, side="right")), len(seq) - 1)
        return np.tile([seq[k][0], 0.0, 0.0], (n, 1))
    return f


def step_transitions(env: VecEnv, policy: Policy,
                     sequences: dict[str, tuple[tuple[float, float], ...]] | None = None,
                     settled_s: float = 3.0, rule: ContactRule = DEFAULT_RULE,
                     joint_names: list[str] | None = None) -> dict[str, Any]:
    """Each sequence over all of `env`'s environments; survival and per segment speed/gait."""
    names = joint_names or [f"j{k}" for k in range(env.nu)]
    out_rows, seg_rows = [], []
    for name, seq in (sequences or SEQUENCES).items():
        total = sum(d for _, d in seq)
        rec = record(env, policy, sequence_schedule(seq, env.n), int(round(total / env.dt)))
        survived = int((rec.fell_at < 0).sum())
        out_rows.append({"sequence": name, "episodes": env.n, "survived": survived,
                         "survival": survived / env.n})
        end = 0.0
        for k, (v, d) in enumerate(seq):
            end += d
            a, b = int(round((end - settled_s) / env.dt)), int(round(end / env.dt))
            alive = [m for m in (window_metrics(rec, i, a, b, rule, names, env.q_lo, env.q_hi)
                                 for i in range(env.n)) if m is not None]
            gaits = [m["gait"] for m in alive]
            seg_rows.append({"sequence": name, "segment": k, "command_m_s": v,
                             "envs_alive": len(alive),
                             "speed_heading_m_s": float(np.mean([m["speed_heading_m_s"]
                                                                 for m in alive]))
                             if alive else float("nan"),
                             "gait": max(set(gaits), key=gaits.count) if gaits else "fell"})
    return {"table": pd.DataFrame(out_rows), "segments": pd.DataFrame(seg_rows)}
