"""The paper's evaluation experiments as functions: a policy and an env in, tables out.

Every number is computed from the recorded physics (hmimic.eval.rollout), never from the
policy's outputs. The env is built by the caller with the protocol's number of environments,
pushes off (the push matrix scripts its own) and a long episode, so only falls end one.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from hmimic.eval.gait import (
    DEFAULT_RULE,
    ContactRule,
    base_yaw,
    classify_gait,
    contact_slip_metrics,
    force_and_power_metrics,
    force_contact,
    gait_metrics,
    heading_speed,
    kinematic_contact,
    mask_runs,
    midstance_knee,
    per_cycle_speed,
    stance_metrics,
    yaw_of,
)
from hmimic.eval.posture import joint_gaps, posture_metrics
from hmimic.eval.rollout import Hook, Policy, Recording, constant, ramp, record
from hmimic.eval.stats import wilson_interval
from hmimic.sim.env import VecEnv
from hmimic.sim.reference import ClipArrays, clip_style_features

Array = NDArray[np.float64]
SOLE_LOADED_N = DEFAULT_RULE.stance_force_n  # a sole carries weight above this force (sensor)


KINEMATIC_KEYS = ("step_freq_hz", "stride_m", "duty", "double_support", "flight", "clearance_m",
                  "slip_m_s")


def window_metrics(rec: Recording, i: int, start: int, stop: int, rule: ContactRule,
                   joint_names: list[str], q_lo: Array, q_hi: Array,
                   knees: tuple[int, int] | None = None) -> dict[str, Any] | None:
    """Gait and posture metrics of environment i over steps [start, stop), None if it was
    not alive for at least half of them. Stance is the force rule's (hmimic.eval.gait.
    force_contact); the kinematic rule's numbers are kept beside them as `<key>_kin`."""
    w = rec.env(i, start, stop)
    if len(w["base_pos_m"]) < max(0.5 * (stop - start), 10):
        return None
    ground = w["ground_under_soles_m"]
    c = force_contact(w["sole_force_z_n"], rec.dt_s, rule)
    m: dict[str, Any] = gait_metrics(w["sole_pos_world_m"], w["base_pos_m"],
                                     w["base_quat_wxyz"], rec.dt_s, rule, ground, contact=c)
    c_kin = kinematic_contact(w["sole_pos_world_m"], rec.dt_s, rule, ground)
    kin = stance_metrics(c_kin, w["sole_pos_world_m"], rec.dt_s, ground)
    m |= {f"{k}_kin": kin[k] for k in KINEMATIC_KEYS}
    if "contact_slip_m_s" in w:
        m |= contact_slip_metrics(w["contact_slip_m_s"], c)
    m["duty_force"], m["flight_force"] = m["duty"], m["flight"]
    m |= force_and_power_metrics(w["sole_force_z_n"], c, rec.body_weight_n,
                                 w.get("joint_torque_nm"), w.get("qvel"),
                                 float(m["speed_heading_m_s"]))
    m["gait"] = classify_gait(m, rule)  # physics flight: a sliding foot is not a flight
    m["mean_force_z_n_l"], m["mean_force_z_n_r"] = (float(x) for x in w["sole_force_z_n"].mean(0))
    m.update(posture_metrics(w["q"], joint_names, q_lo, q_hi))
    if knees is not None:
        m["knee_midstance_rad"] = midstance_knee(c, w["q"][:, list(knees)])
    cmd = w["command"][:, 0]
    m["command_m_s"] = float(cmd.mean())
    m["tracking_error_m_s"] = float(abs(m["speed_heading_m_s"] - cmd.mean()))
    return m


# ---------------------------------------------------------------------------------- sweep
def velocity_sweep(env: VecEnv, policy: Policy, v_max: float, accel: float = 0.1,
                   bin_m_s: float = 0.25, hold_s: float = 2.0, rule: ContactRule = DEFAULT_RULE,
                   joint_names: list[str] | None = None) -> dict[str, Any]:
    """Paper Fig. 4: forward command ramped 0 -> v_max; a table per command bin and the time
    series (env 0) for the plots."""
    names = joint_names or [f"j{k}" for k in range(env.nu)]
    steps = int(round((hold_s + v_max / accel + 1.0) / env.dt))
    rec = record(env, policy, ramp(v_max, accel, env.n, hold_s), steps)
    cmd = rec.command[:, 0, 0]
    rows = []
    edges = np.arange(0.0, v_max + 1e-9, bin_m_s)
    for lo in edges:
        sel = np.flatnonzero((cmd >= lo - 1e-9) & (cmd < lo + bin_m_s - 1e-9))
        if len(sel) < 10:
            continue
        per_env = [window_metrics(rec, i, int(sel[0]), int(sel[-1]) + 1, rule, names, env.q_lo,
                                  env.q_hi) for i in range(env.n)]
        alive = [m for m in per_env if m is not None]
        falls = int(sum((rec.fell_at >= sel[0]) & (rec.fell_at <= sel[-1])))
        rows.append(bin_row(lo, bin_m_s, alive, falls, env.n))
    table = pd.DataFrame(rows)
    return {"table": table, "recording": rec, "transitions": detect_transitions(table),
            "series": sweep_series(rec, rule)}


def bin_row(lo: float, width: float, alive: list[dict[str, Any]], falls: int, n: int
             ) -> dict[str, Any]:
    row: dict[str, Any] = {"bin_m_s": f"{lo:.2f}-{lo + width:.2f}", "envs_alive": len(alive),
                           "falls": falls}
    keys = ("command_m_s", "tracking_error_m_s", "speed_heading_m_s", "speed_world_x_m_s",
            "yaw_rate_deg_s", "step_freq_hz_l", "step_freq_hz_r", "stride_m", "duty",
            "double_support", "flight", "duty_force", "flight_force", "clearance_m", "slip_m_s",
            "base_height_m", "trunk_pitch_deg", "peak_force_bw", "power_w", "cost_of_transport",
            *(f"{k}_kin" for k in KINEMATIC_KEYS))
    for k in keys:
        vals = [m[k] for m in alive if k in m and np.isfinite(m[k])]
        row[k] = float(np.mean(vals)) if vals else float("nan")
    gaits = [m["gait"] for m in alive]
    row["gait"] = max(set(gaits), key=gaits.count) if gaits else "fell"
    return row


def detect_transitions(table: pd.DataFrame) -> list[dict[str, Any]]:
    """Command bins where the majority gait changes (stand -> walk -> run)."""
    out: list[dict[str, Any]] = []
    if table.empty:
        return out
    g = table["gait"].tolist()
    for k in range(1, len(g)):
        if g[k] != g[k - 1]:
            out.append({"from": g[k - 1], "to": g[k], "at_bin_m_s": table["bin_m_s"].iloc[k]})
    return out


def sweep_series(rec: Recording, rule: ContactRule, i: int = 0) -> pd.DataFrame:
    """Time series of environment i for the plots: command, measured speed, foot forces."""
    n = int(rec.alive[:, i].sum())
    w = rec.env(i)
    along, world_x = heading_speed(w["base_pos_m"], w["base_quat_wxyz"], rec.dt_s)
    c = force_contact(w["sole_force_z_n"], rec.dt_s, rule)
    mids, cyc = per_cycle_speed(c, along, rec.dt_s)
    t = np.arange(n) * rec.dt_s
    df = pd.DataFrame({"t_s": t, "command_m_s": w["command"][:, 0], "speed_heading_m_s": along,
                       "speed_world_x_m_s": world_x, "force_z_l_n": w["sole_force_z_n"][:, 0],
                       "force_z_r_n": w["sole_force_z_n"][:, 1], "contact_l": c[:, 0],
                       "contact_r": c[:, 1]})
    df["cycle_speed_m_s"] = (np.interp(t, mids, cyc, left=np.nan, right=np.nan)  # no cycle: none
                             if len(mids) > 1 else np.nan)
    return df


# ------------------------------------------------------------------------ gait vs reference
def clip_speed(c: ClipArrays) -> float:
    along, _ = heading_speed(c.root_pos_m, c.root_quat_wxyz, 1.0 / c.fps)
    return float(along.mean())


def reference_metrics(c: ClipArrays, rule: ContactRule, joint_names: list[str], q_lo: Array,
                      q_hi: Array, knees: tuple[int, int] | None = None) -> dict[str, Any]:
    dt = 1.0 / c.fps
    contact = kinematic_contact(c.feet_pos_world_m, dt, rule, speed_m_s=clip_speed(c))
    m: dict[str, Any] = gait_metrics(c.feet_pos_world_m, c.root_pos_m, c.root_quat_wxyz, dt, rule,
                                     contact=contact)
    m.update(posture_metrics(c.q, joint_names, q_lo, q_hi))
    if knees is not None:
        m["knee_midstance_rad"] = midstance_knee(contact, c.q[:, list(knees)])
    m["command_m_s"] = clip_speed(c)
    return m


def gait_vs_reference(env_for: Any, policy: Policy, clips: list[ClipArrays], reps: int,
                      joint_names: list[str], rule: ContactRule = DEFAULT_RULE,
                      accel: float = 0.5, settle_s: float = 2.0, window_s: float = 8.0,
                      hooks: tuple[Hook, ...] = (), knees: tuple[int, int] | None = None
                      ) -> dict[str, Any]:
    """Policy at each clip's measured speed (reps envs each) beside the clip itself.

    env_for(n) builds an env of n environments; `hooks` run before each step (e.g. the heading
    hold of hmimic.eval.rollout). Returns the side-by-side table and, per clip, the policy's
    style features of the analysed window (for the W-1 distance)."""
    speeds = np.array([clip_speed(c) for c in clips])
    n = len(clips) * reps
    env = env_for(n)
    target = np.repeat(speeds, reps)
    ramp_s = float(target.max() / accel)
    start = int(round((ramp_s + settle_s) / env.dt))
    steps = start + int(round(window_s / env.dt))

    def schedule(t: int, s: float) -> Array:
        v = np.minimum(target, accel * s)
        return np.stack([v, 0 * v, 0 * v], axis=1)
    rec = record(env, policy, schedule, steps, hooks, contact_slip=True)
    rows, feats, gaps = [], {}, []
    for k, c in enumerate(clips):
        ref = reference_metrics(c, rule, joint_names, env.q_lo, env.q_hi, knees)
        ids = range(k * reps, (k + 1) * reps)
        pol = [window_metrics(rec, i, start, steps, rule, joint_names, env.q_lo, env.q_hi,
                              knees) for i in ids]
        alive = [m for m in pol if m is not None]
        rows.append(_pair_row(c, ref, alive, reps))
        wins = [rec.env(i, start, steps) for i in ids]
        feats[c.name] = np.concatenate([w["style"] for w in wins])
        q_pol = [w["q"] for w, m in zip(wins, pol, strict=True) if m is not None]
        if q_pol:
            gaps += [{"clip": c.name, **g}
                     for g in joint_gaps(np.concatenate(q_pol), c.q, joint_names)]
    return {"table": pd.DataFrame(rows), "policy_features": feats,
            "joint_gaps": pd.DataFrame(gaps),
            "reference_features": {c.name: clip_style_features(c) for c in clips},
            "recording": rec, "window": (start, steps), "reps": reps}


PAIR_KEYS = ("step_freq_hz", "stride_m", "duty", "double_support", "flight", "clearance_m",
             "slip_m_s", "slip_early_m_s", "slip_mid_m_s", "slip_late_m_s", "contact_slip_m_s",
             "contact_slip_late_m_s", "speed_heading_m_s", "yaw_rate_deg_s", "yaw_sway_deg",
             "step_time_asym", "step_length_asym",
             "base_height_m", "trunk_pitch_deg", "amplitude_rad_LARM", "amplitude_rad_RARM",
             "amplitude_rad_LLEG", "amplitude_rad_CHEST", "knee_midstance_rad", "near_limit_max",
             "joints_near_limit_over_20pct")


def _pair_row(c: ClipArrays, ref: dict[str, Any], alive: list[dict[str, Any]], reps: int
              ) -> dict[str, Any]:
    row: dict[str, Any] = {"clip": c.name, "label": c.label, "command_m_s": ref["command_m_s"],
                           "survived": f"{len(alive)}/{reps}", "gait_ref": ref["gait"],
                           "gait_policy": alive[0]["gait"] if alive else "fell"}
    for k in PAIR_KEYS:
        row[f"{k}_ref"] = ref.get(k, float("nan"))
        vals = [m[k] for m in alive if k in m and np.isfinite(m[k])]
        row[f"{k}_policy"] = float(np.mean(vals)) if vals else float("nan")
    for k in ("duty_force", "flight_force"):
        row[f"{k}_policy"] = float(np.mean([m[k] for m in alive])) if alive else float("nan")
    return row


# --------------------------------------------------------------------------- push matrix
DIRECTIONS = ("forward", "forward-left", "left", "back-left", "back", "back-right", "right",
              "forward-right")


def swings(sole_force_z_n: Array, dt_s: float, min_swing_s: float = 0.06) -> list[int]:
    """The steps at which a sole (T, soles) lifts off for a swing of at least `min_swing_s`
    that starts after the window's first step and ends (the sole set down) inside it, sorted."""
    lifts = []
    for k in range(sole_force_z_n.shape[1]):
        loaded = sole_force_z_n[:, k] > SOLE_LOADED_N
        lifts += [s for s, e, v in mask_runs(loaded) if not v and s > 0
                  and e < len(loaded) and (e - s) * dt_s >= min_swing_s]
    return sorted(lifts)


def push_response(sole_force_z_n: Array, fell_at: Array, push_step: int, dt_s: float,
                  min_swing_s: float = 0.06) -> pd.DataFrame:
    """What each robot did after a kick at `push_step`, from its sole force sensors: the
    recovery steps (a sole lifted after the kick and set down again before the fall, at least
    `min_swing_s` in the air), the delay to the first liftoff, and the time to the fall (NaN
    where it stood)."""
    rows = []
    for i in range(sole_force_z_n.shape[1]):
        end = int(fell_at[i]) if fell_at[i] >= 0 else len(sole_force_z_n)
        lifts = swings(sole_force_z_n[push_step:end, i], dt_s, min_swing_s)
        rows.append({"steps": len(lifts),
                     "first_step_s": lifts[0] * dt_s if lifts else float("nan"),
                     "fall_after_s": ((fell_at[i] - push_step) * dt_s if fell_at[i] >= push_step
                                      else float("nan"))})
    return pd.DataFrame(rows)


def push_matrix(env: VecEnv, policy: Policy, magnitudes: Array, reps: int, walk_m_s: float,
                push_at_s: float = 3.0, after_s: float = 5.0,
                accel_m_s2: float | None = None) -> pd.DataFrame:
    """Paper Fig. 6: one scripted velocity kick per episode, 8 directions relative to the
    robot's heading x magnitudes x reps; survival = no fall until after_s past the kick.
    env must have len(DIRECTIONS) * len(magnitudes) * reps environments. `accel_m_s2`: the
    forward command ramps to walk_m_s at that rate (a run is not started from a standstill by a
    step command), else it holds walk_m_s from the start."""
    nd, nm = len(DIRECTIONS), len(magnitudes)
    assert env.n == nd * nm * reps, (env.n, nd, nm, reps)
    ang = np.repeat(np.arange(nd) * np.pi / 4, nm * reps)
    mag = np.tile(np.repeat(magnitudes, reps), nd)
    push_step = int(round(push_at_s / env.dt))

    def kick(e: VecEnv, t: int) -> None:
        if t == push_step:
            a = yaw_of(e.qpos[:, 3:7]) + ang
            e.kick(np.arange(e.n), np.stack([mag * np.cos(a), mag * np.sin(a)], axis=1))
    steps = push_step + int(round(after_s / env.dt))
    schedule = constant((walk_m_s, 0.0, 0.0), env.n) if accel_m_s2 is None else \
        ramp(walk_m_s, accel_m_s2, env.n, hold_s=0.0)
    rec = record(env, policy, schedule, steps, (kick,))
    survived = rec.alive[-1]
    pre_fall = (rec.fell_at >= 0) & (rec.fell_at < push_step)
    resp = push_response(rec.sole_force_z_n, rec.fell_at, push_step, env.dt)
    rows = []
    for d in range(nd):
        for m in range(nm):
            ids = np.arange(reps) + (d * nm + m) * reps
            r = resp.iloc[ids]
            rows.append({"direction": DIRECTIONS[d], "magnitude_m_s": float(magnitudes[m]),
                         "survival": float(survived[ids].mean()),
                         "fell_before_push": int(pre_fall[ids].sum()),
                         "stepped": float((r["steps"] > 0).mean()),
                         "steps_mean": float(r["steps"].mean()),
                         "first_step_s_median": float(r["first_step_s"].median()),  # NaN-skipping
                         "fall_after_s_median": float(r["fall_after_s"].median())})
    return pd.DataFrame(rows)



# ------------------------------------------------------------------ standing under pushes
# The standard pushes (the training default, sim.env_config.RandomizationConfig): a kick every
# 4-8 s changing the base velocity by up to 0.5 m/s per horizontal axis, uniformly drawn.
STANDARD_PUSHES: dict[str, Any] = {"pushes": True, "push_interval_s": (4.0, 8.0),
                                   "push_velocity_m_s": 0.5}


def stand_under_pushes(env: VecEnv, policy: Policy, seconds: float = 20.0) -> dict[str, Any]:
    """Stand (zero command) for `seconds` from the stand pose under the env's own random pushes
    (build env with them on, e.g. STANDARD_PUSHES); survival = no fall in the episode. Per
    environment: the pushes it took before any fall, and for a fall its time and the time since
    the push before it, and the steps it took (soles lifted and set down, push_response). Per
    push (`push_table`): its velocity change and whether the fall came before the next push."""
    log: list[tuple[int, int, Array]] = []  # (env, step of the kick, dv world xy)
    last: list[Array] = []

    def watch(e: VecEnv, t: int) -> None:  # a push in step t-1 reschedules the next one
        nxt = e.pushes.next_step.copy()
        if last:
            for i in np.flatnonzero(nxt != last[0]):
                log.append((int(i), t - 1, e.pushes.last_dv_world_m_s[i].copy()))
        last[:] = [nxt]
    rec = record(env, policy, constant((0.0, 0.0, 0.0), env.n), int(round(seconds / env.dt)),
                 (watch,))
    pushes = push_table(log, rec)  # a fall's reset reschedules too: pushes after it dropped
    steps = push_response(rec.sole_force_z_n, rec.fell_at, 0, env.dt)["steps"]
    rows = []
    for i, fell in enumerate(rec.fell_at):
        p = pushes["t_s"][pushes["env"] == i].to_numpy()
        rows.append({"env": i, "physics": "nominal" if i == 0 else "randomised",
                     "pushes": len(p), "steps": int(steps[i]),
                     "fell_s": fell * env.dt if fell >= 0 else float("nan"),
                     "since_push_s": (fell * env.dt - p[-1] if fell >= 0 and len(p)
                                      else float("nan"))})
    rc, survivors = env.pushes.rc, int((rec.fell_at < 0).sum())
    return {"table": pd.DataFrame(rows), "push_table": pushes,
            "survival": survivors / env.n, "seconds": seconds, "episodes": env.n,
            "survival_ci95": wilson_interval(survivors, env.n), "recording": rec,
            "pushes": {"interval_s": list(rc.push_interval_s),
                       "max_per_axis_m_s": float(rc.push_velocity_m_s)}}


def push_table(log: list[tuple[int, int, Array]], rec: Recording) -> pd.DataFrame:
    """One row per kick before its environment's fall: time, world velocity change, its
    direction in the base's heading frame at the kick (0 forward, pi/2 left), and whether the
    environment fell before its next kick (`fell_after`), and the recovery steps in between
    (`steps_after`: swings that lift off and land before the next kick or the fall)."""
    rows = [(i, t, dv) for i, t, dv in sorted(log, key=lambda r: (r[0], r[1]))
            if rec.fell_at[i] < 0 or t < rec.fell_at[i]]
    out = []
    for k, (i, t, dv) in enumerate(rows):
        nxt = rows[k + 1][1] if k + 1 < len(rows) and rows[k + 1][0] == i else rec.steps
        yaw = float(yaw_of(rec.base_quat_wxyz[t, i]))
        fell = bool(rec.fell_at[i] >= 0 and rec.fell_at[i] < nxt)
        end = int(rec.fell_at[i]) if fell else nxt
        n_steps = len(swings(rec.sole_force_z_n[t:end, i], rec.dt_s))
        out.append({"env": i, "t_s": t * rec.dt_s, "dv_x_m_s": float(dv[0]),
                    "dv_y_m_s": float(dv[1]), "dv_m_s": float(np.hypot(*dv)),
                    "direction_rad": float(np.angle(np.exp(1j * (np.arctan2(dv[1], dv[0])
                                                                  - yaw)))),
                    "fell_after": fell,
                    "fall_after_s": (rec.fell_at[i] - t) * rec.dt_s if fell else float("nan"),
                    "steps_after": n_steps})
    cols = ["env", "t_s", "dv_x_m_s", "dv_y_m_s", "dv_m_s", "direction_rad", "fell_after",
            "fall_after_s", "steps_after"]
    return pd.DataFrame(out, columns=cols)


# --------------------------------------------------------------------------- yaw tracking
def turn_tracking(env: VecEnv, policy: Policy, speeds_m_s: Array, yaw_rates_rad_s: Array,
                  reps: int, hold_s: float = 2.0, accel: float = 0.5, settle_s: float = 2.0,
                  window_s: float = 6.0) -> dict[str, Any]:
    """Heading-rate tracking: every (forward speed, yaw rate) pair, reps envs each, from hold_s
    of standing (forward speed ramped at `accel`, yaw rate stepped); the base's world yaw rate
    over the last window_s. Per speed, a line fit of measured on commanded yaw rate: gain 1 and
    bias 0 is perfect tracking. env must have len(speeds) * len(yaw_rates) * reps envs."""
    grid = np.array([(v, w) for v in speeds_m_s for w in yaw_rates_rad_s], dtype=float)
    cmd = np.repeat(grid, reps, axis=0)
    assert env.n == len(cmd), (env.n, len(cmd))
    start = int(round((hold_s + cmd[:, 0].max() / accel + settle_s) / env.dt))
    steps = start + int(round(window_s / env.dt))

    def schedule(t: int, s: float) -> Array:
        on = s >= hold_s
        v = np.minimum(cmd[:, 0], accel * max(s - hold_s, 0.0))
        return np.stack([v, 0 * v, cmd[:, 1] * on], axis=1)
    rec = record(env, policy, schedule, steps)
    alive = rec.alive[-1]
    yaw = base_yaw(rec.base_quat_wxyz[start:steps].transpose(1, 0, 2))  # (N, T)
    rate = np.degrees((yaw[:, -1] - yaw[:, 0]) / ((steps - start - 1) * env.dt))
    rows = []
    for k, (v, w) in enumerate(grid):
        ids = np.arange(reps) + k * reps
        ok = ids[alive[ids]]
        rows.append({"command_m_s": v, "command_yaw_deg_s": float(np.degrees(w)),
                     "survived": f"{len(ok)}/{reps}",
                     "yaw_rate_deg_s": float(rate[ok].mean()) if len(ok) else float("nan")})
    table = pd.DataFrame(rows)
    return {"table": table, "fit": _yaw_fit(table), "recording": rec, "window": (start, steps)}


def _yaw_fit(table: pd.DataFrame) -> list[dict[str, float]]:
    """Per forward speed: measured = gain * commanded + bias [deg/s] (least squares)."""
    out = []
    for v, g in table.dropna(subset=["yaw_rate_deg_s"]).groupby("command_m_s"):
        x, y = g["command_yaw_deg_s"].to_numpy(), g["yaw_rate_deg_s"].to_numpy()
        gain, bias = np.polyfit(x, y, 1) if len(np.unique(x)) > 1 else (float("nan"), y.mean())
        out.append({"command_m_s": float(v), "gain": float(gain), "bias_deg_s": float(bias),
                    "max_abs_error_deg_s": float(np.abs(y - x).max())})
    return out


# -------------------------------------------------------------------------------- stairs
def stairs_trial(env: VecEnv, policy: Policy, layout: dict[str, float], command_m_s: float,
                 seconds: float) -> dict[str, Any]:
    """Blind stairs: success = past the end of the flight without falling."""
    steps = int(round(seconds / env.dt))
    rec = record(env, policy, constant((command_m_s, 0.0, 0.0), env.n), steps)
    x_max = np.array([rec.env(i)["base_pos_m"][:, 0].max() if rec.alive[:, i].any() else 0.0
                      for i in range(env.n)])
    fell = rec.fell_at >= 0
    return {"envs": env.n, "command_m_s": command_m_s,
            "reached_landing": float((x_max > layout["landing_start_x_m"]).mean()),
            "success": float(((x_max > layout["end_x_m"]) & ~fell).mean()),
            "fell": float(fell.mean()), "mean_max_x_m": float(x_max.mean())}
