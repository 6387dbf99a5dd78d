"""One clip through the retarget core: targets -> foot locking -> sequential IK -> smoothing ->
ground alignment -> velocities, contacts and quality metrics. Arrays in, arrays out."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hmimic.retarget import post
from hmimic.retarget.config import RetargetConfig
from hmimic.retarget.ik import IkProblem, IkWeights, IpoptSolver, solve_gn
from hmimic.retarget.targets import Targets, build_targets
from hmimic.robot.kinematics import fk_frames
from hmimic.skeleton.binding import Binding
from hmimic.skeleton.rotations import rotation_angle
from hmimic.skeleton.tree import Motion

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RobotLimits:
    q_lower: Array
    q_upper: Array
    v_max: Array
    nominal_q: Array


@dataclass
class RetargetOutput:
    t_s: Array
    root_pos_m: Array  # (T, 3) world, after ground alignment
    root_rot: Array  # (T, 3, 3) world
    q: Array  # (T, n) [rad]
    dq: Array  # (T, n) [rad/s]
    root_lin_vel_world_m_s: Array
    root_ang_vel_world_rad_s: Array
    frame_pos_world_m: Array  # (T, k, 3) IK frames (key joints then EEs), final
    contact: NDArray[np.bool_]  # (T, 2) left/right
    targets: Targets
    quality: dict[str, Any] = field(default_factory=dict)


def is_tpose_frame(motion_row: Array, rot_cols: Array) -> bool:
    """cgspeed conversions start with a T-pose frame: the root rotation exactly zero and the
    joint rotations mostly zero (MotionBuilder rigs) or all within a degree (DAZ rigs)."""
    vals = motion_row[rot_cols]
    return bool(np.all(vals[:3] == 0) and (np.mean(vals == 0) > 0.8
                                           or np.mean(np.abs(vals)) < 1.0))


def _foot_indices(binding: Binding, cfg: RetargetConfig) -> list[tuple[int, list[int]]]:
    """Per foot: its EE index and the key joints that move with the sole (ankle, toe)."""
    out = []
    for name in cfg.feet:
        e = next((i for i, x in enumerate(binding.end_effectors) if x.name == name), None)
        if e is None:
            continue
        side = name.split("_")[0]
        keys = [i for i, k in enumerate(binding.key_joints)
                if k.role in (f"{side}_ankle", f"{side}_toe")]
        out.append((e, keys))
    return out


def _lock(tg: Targets, binding: Binding, cfg: RetargetConfig,
          dt: float) -> tuple[Targets, NDArray[np.bool_]]:
    feet = _foot_indices(binding, cfg)
    soles = np.stack([tg.ee_pos_world_m[:, e] for e, _ in feet], axis=1)
    floor = float(np.percentile(soles[..., 2].min(axis=1), 2)) if len(feet) else 0.0
    contact = np.stack([post.contact_labels(soles[:, i], dt, floor, cfg.contact_height_m,
                                            cfg.contact_speed_m_s) for i in range(len(feet))],
                       axis=1)
    if not cfg.foot_lock:
        return tg, contact
    key, ee = tg.key_pos_world_m.copy(), tg.ee_pos_world_m.copy()
    for i, (e, ks) in enumerate(feet):
        corr = post.lock_feet(soles[:, i], contact[:, i], floor)
        ee[:, e] += corr
        for k in ks:
            key[:, k] += corr
    return Targets(tg.t_s, tg.root_pos_m, tg.root_rot, key, ee, tg.ee_rot_world,
                   tg.src_pos_world_m), contact


def solve_sequence(prob: IkProblem, tg: Targets, lim: RobotLimits, cfg: RetargetConfig,
                   dt: float, ee_weight: Array | None = None) -> tuple[Array, int, float]:
    """Sequential, warm-started IK; ee_weight (T, n_ee) scales each end-effector goal."""
    key, eep, eer = tg.local()
    kap = cfg.kappa
    w = IkWeights(kap[0], kap[1], kap[2], cfg.rot_weight_m_per_rad)
    ipopt = IpoptSolver(prob) if cfg.solver == "ipopt" else None
    step = lim.v_max * cfg.vel_limit_scale * dt
    q = lim.nominal_q.copy()
    out = np.empty((len(key), len(q)))
    fails = 0
    t0 = time.perf_counter()
    for t in range(len(key)):
        lb, ub = lim.q_lower, lim.q_upper
        if t > 0:  # hard velocity limits from the previous frame
            lb, ub = np.maximum(lb, q - step), np.minimum(ub, q + step)
        p = prob.params(key[t, 1:], eep[t], eer[t], q, w,
                        ee_weight=None if ee_weight is None else ee_weight[t])
        if ipopt is not None:
            q, st = ipopt(q, p, lb, ub)
        else:
            q_in = q
            q, st = solve_gn(prob, q_in, p, lb, ub, max_iter=cfg.max_iter if t else 50)
            if not st.success:  # rare hard frames: keep iterating from where it stopped
                q, st = solve_gn(prob, q, p, lb, ub, max_iter=cfg.max_iter_hard)
        fails += not st.success
        out[t] = q
    return out, fails, len(key) / (time.perf_counter() - t0)


def _smooth(x: Array, cfg: RetargetConfig) -> Array:
    if cfg.smoothing == "zero_lag":
        return post.ema_zero_lag(x, cfg.smoothing_alpha)
    if cfg.smoothing == "ema":
        return post.ema(x, cfg.smoothing_alpha)
    return x


def smooth_targets(tg: Targets, cfg: RetargetConfig) -> Targets:
    """Smooth the targets before the IK (not the joint output, which would undo foot locks)."""
    def sm(x: Array) -> Array:
        return _smooth(x, cfg)
    return Targets(tg.t_s, sm(tg.root_pos_m), post.smooth_rotations(tg.root_rot, sm),
                   sm(tg.key_pos_world_m), sm(tg.ee_pos_world_m),
                   post.smooth_rotations(tg.ee_rot_world, sm), tg.src_pos_world_m)


def retarget_motion(motion: Motion, binding: Binding, prob: IkProblem, lim: RobotLimits,
                    sole_corners_m: Array, cfg: RetargetConfig, skip_first: int = 0
                    ) -> RetargetOutput:
    """Retarget one clip. sole_corners_m: (2, c, 3) sole outline points in each sole frame."""
    dt = 1.0 / cfg.fps
    raw = build_targets(motion, binding, cfg.fps, skip_first, cfg.bone_mode == "aligned")
    tg = smooth_targets(raw, cfg)
    jerk = (post.mean_jerk(raw.key_pos_world_m, dt), post.mean_jerk(tg.key_pos_world_m, dt))
    tg, contact_in = _lock(tg, binding, cfg, dt)
    ew = np.ones((len(tg.t_s), prob.n_ee))
    for i, (e, _) in enumerate(_foot_indices(binding, cfg)):
        ew[contact_in[:, i], e] = cfg.contact_sole_weight
    q, fails, fps_solve = solve_sequence(prob, tg, lim, cfg, dt, ew)
    root_rot, root_pos = tg.root_rot, tg.root_pos_m
    fr, fp = fk_frames(prob.tree, q, root_rot, root_pos)
    feet = _foot_indices(binding, cfg)
    sole_ids = [prob.n_key + e for e, _ in feet]
    lowest = _lowest_sole_points(fr[:, sole_ids], fp[:, sole_ids], sole_corners_m)
    contact = np.stack([post.contact_labels(np.column_stack([fp[:, s, :2], lowest[:, i]]), dt,
                                            float(np.percentile(lowest.min(axis=1), 2)),
                                            cfg.contact_height_m, cfg.contact_speed_m_s)
                        for i, s in enumerate(sole_ids)], axis=1)
    off = post.ground_offset(lowest.min(axis=1), np.asarray(contact.any(axis=1), dtype=bool))
    root_pos = root_pos + np.column_stack([np.zeros((len(off), 2)), off])
    fp = fp + np.column_stack([np.zeros((len(off), 2)), off])[:, None]
    lowest = lowest + off[:, None]
    contact = np.stack([lowest[:, i] < 0.01 for i in range(len(sole_ids))], axis=1) & contact
    out = RetargetOutput(tg.t_s, root_pos, root_rot, q, post.differentiate(q, dt),
                         post.differentiate(root_pos, dt),
                         post.angular_velocity_world(root_rot, dt), fp, contact, tg)
    out.quality = quality(out, prob, lim, cfg, jerk, fails, fps_solve, lowest, sole_ids)
    return out


def _lowest_sole_points(rot: Array, pos: Array, corners: Array) -> Array:
    """(T, 2) lowest world z of each sole's outline."""
    pts = pos[:, :, None] + np.einsum("tfab,fcb->tfca", rot, corners)
    return pts[..., 2].min(axis=2)


def quality(o: RetargetOutput, prob: IkProblem, lim: RobotLimits, cfg: RetargetConfig,
            jerk: tuple[float, float], fails: int, fps_solve: float, lowest: Array,
            sole_ids: list[int]) -> dict[str, Any]:
    """Per-clip report. jerk_before/after: mean |d^3 p / dt^3| of the key-joint targets
    [m/s^3] before and after smoothing; joint_jerk_rad_s3: the same of the output joints."""
    dt = 1.0 / cfg.fps
    fr, fp = fk_frames(prob.tree, o.q)  # root frame, smoothed output
    key, eep, eer = o.targets.local()
    kerr = np.linalg.norm(fp[:, :prob.n_key] - key[:, 1:], axis=-1)
    perr = np.linalg.norm(fp[:, prob.n_key:] - eep, axis=-1)
    rerr = rotation_angle(np.swapaxes(eer, -1, -2) @ fr[:, prob.n_key:])
    vel = np.diff(o.q, axis=0) / dt
    vmax = lim.v_max * cfg.vel_limit_scale
    skate = [np.linalg.norm(post.differentiate(o.frame_pos_world_m[:, s, :2], dt), axis=1)
             [o.contact[:, i]] for i, s in enumerate(sole_ids)]
    skate_all = np.concatenate(skate) if skate else np.zeros(0)
    q_metrics: dict[str, Any] = {
        "frames": int(len(o.q)), "fps": cfg.fps,
        "key_joint_err_mean_m": float(kerr.mean()), "key_joint_err_max_m": float(kerr.max()),
        "ee_pos_err_mean_m": float(perr.mean()), "ee_rot_err_mean_rad": float(rerr.mean()),
        "joint_limit_violations": int(np.sum((o.q < lim.q_lower - 1e-9)
                                             | (o.q > lim.q_upper + 1e-9))),
        "joint_vel_limit_violations": int(np.sum(np.abs(vel) > vmax * (1 + 1e-9) + 1e-12)),
        "foot_skate_mean_m_s": float(skate_all.mean()) if len(skate_all) else 0.0,
        "contact_fraction": float(o.contact.mean()),
        "penetration_max_m": float(max(0.0, -lowest.min())),
        "jerk_before": jerk[0], "jerk_after": jerk[1],
        "joint_jerk_rad_s3": post.mean_jerk(o.q, dt),
        "solver_failures": int(fails), "solve_frames_per_s": float(fps_solve),
    }
    th = cfg.thresholds
    reasons = [k for k, bad in [
        ("key_joint_err_mean_m", q_metrics["key_joint_err_mean_m"] > th.key_joint_err_mean_m),
        ("foot_skate_mean_m_s", q_metrics["foot_skate_mean_m_s"] > th.foot_skate_mean_m_s),
        ("penetration_max_m", q_metrics["penetration_max_m"] > th.penetration_max_m),
        ("solver_failures", fails > th.solver_failure_fraction * len(o.q)),
        ("limits", q_metrics["joint_limit_violations"] + q_metrics["joint_vel_limit_violations"]
         > 0)] if bad]
    q_metrics["flagged"] = bool(reasons)
    q_metrics["flag_reasons"] = reasons
    return q_metrics
