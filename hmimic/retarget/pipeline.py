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
from hmimic.retarget.ik import IkProblem, IkWeights, IpoptSolver, root_rotation, solve_gn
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
    joint_names: tuple[str, ...] = ()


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


def _travel(xy: Array) -> Array:
    """(T,) distance travelled [m] along a horizontal path (T, 2)."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])


def _source_contact(tg: Targets, motion: Motion, binding: Binding,
                    feet: list[tuple[int, list[int]]], cfg: RetargetConfig,
                    dt: float) -> NDArray[np.bool_]:
    """(T, 2) contact of the human's own feet: each foot's source ankle and toe joints (the
    heel rests at a strike, the ball at toe-off), at the source's scale, above the source's
    floor (post.floor_line). The speed threshold grows with the clip: max(contact_speed_m_s,
    contact_speed_fraction x the mean root speed), since a running foot lands at 1-1.5 m/s and
    comes to rest over a few frames."""
    src = tg.src_pos_world_m
    idx = [[motion.skeleton.index(binding.key_joints[k].source) for k in ks] for _, ks in feet]
    lowest = np.stack([src[:, i, 2].min(axis=1) for i in idx], axis=1)
    root = src[:, motion.skeleton.index(binding.key_joints[0].source), :2]
    floor = post.floor_line(lowest.min(axis=1), _travel(root), int(cfg.fps),
                            0.5 * cfg.contact_height_m)
    speed = float(np.mean(np.linalg.norm(post.differentiate(root, dt), axis=1)))
    v_max = max(cfg.contact_speed_m_s, cfg.contact_speed_fraction * speed)
    return np.stack([post.contact_labels(src[:, i], dt, floor, cfg.contact_height_m, v_max)
                     for i in idx], axis=1)


def _lock(tg: Targets, motion: Motion, binding: Binding, cfg: RetargetConfig, dt: float,
          corners: Array) -> tuple[Targets, NDArray[np.bool_]]:
    """Contact labels of the feet (the human's, or the scaled sole goals', cfg.contact_from)
    and, with foot_lock, sole goals held still on the floor during contact.

    Heights are those of each sole's lowest outline point (a toe or heel strike counts)."""
    feet = _foot_indices(binding, cfg)
    if not feet:
        return tg, np.zeros((len(tg.t_s), 0), dtype=bool)
    ids = [e for e, _ in feet]
    soles = tg.ee_pos_world_m[:, ids]
    lowest = _lowest_sole_points(tg.ee_rot_world[:, ids], soles, corners[:len(ids)])
    track = np.concatenate([soles[..., :2], lowest[..., None]], axis=-1)
    band = 0.5 * cfg.contact_height_m
    floor: Array | float  # a line along the travel (a tilted source floor), or one height
    if cfg.contact_from == "source" and all(ks for _, ks in feet):
        contact = _source_contact(tg, motion, binding, feet, cfg, dt)
        floor = post.floor_line(lowest.min(axis=1), _travel(tg.root_pos_m[:, :2]),
                                int(cfg.fps), band)
    else:
        floor = post.floor_height(lowest.min(axis=1), band)
        contact = np.stack([post.contact_labels(track[:, i], dt, floor, cfg.contact_height_m,
                                                cfg.contact_speed_m_s)
                            for i in range(len(feet))], axis=1)
    if not cfg.foot_lock:
        return tg, contact
    key, ee = tg.key_pos_world_m.copy(), tg.ee_pos_world_m.copy()
    for i, (e, ks) in enumerate(feet):
        corr = post.lock_feet(track[:, i], contact[:, i], floor, cfg.lock_ramp_frames)
        ee[:, e] += corr
        for k in ks:
            key[:, k] += corr
    return Targets(tg.t_s, tg.root_pos_m, tg.root_rot, key, ee, tg.ee_rot_world,
                   tg.src_pos_world_m), contact


def _bounds(prob: IkProblem, lim: RobotLimits, cfg: RetargetConfig,
            dt: float) -> tuple[Array, Array, Array]:
    """Position bounds and per-frame step bounds of x = [theta, rho, tau]."""
    step = lim.v_max * cfg.vel_limit_scale * dt
    if not prob.n_root:
        return lim.q_lower, lim.q_upper, step
    r, p = cfg.root_rot_max_rad, cfg.root_pos_max_m
    lo = np.concatenate([lim.q_lower, [-r] * 3, [-p] * 3])
    hi = np.concatenate([lim.q_upper, [r] * 3, [p] * 3])
    root_step = np.array([cfg.root_rot_rate_rad_s] * 3 + [cfg.root_pos_rate_m_s] * 3) * dt
    return lo, hi, np.concatenate([step, root_step])


def solve_sequence(prob: IkProblem, tg: Targets, lim: RobotLimits, cfg: RetargetConfig,
                   dt: float, ee_weight: Array | None = None) -> tuple[Array, int, float]:
    """Sequential, warm-started IK; ee_weight (T, n_ee) scales each end-effector goal."""
    key, eep, eer = tg.local()
    kap = cfg.kappa
    w = IkWeights(kap[0], kap[1], kap[2], cfg.rot_weight_m_per_rad, cfg.root_rot_weight_per_rad,
                  cfg.root_pos_weight_per_m)
    ipopt = IpoptSolver(prob) if cfg.solver == "ipopt" else None
    lo, hi, step = _bounds(prob, lim, cfg, dt)
    q = np.concatenate([lim.nominal_q, np.zeros(prob.n_root)])
    out = np.empty((len(key), len(q)))
    fails = 0
    t0 = time.perf_counter()
    for t in range(len(key)):
        lb, ub = lo, hi
        if t > 0:  # hard velocity limits from the previous frame
            lb, ub = np.maximum(lb, q - step), np.minimum(ub, q + step)
        p = prob.params(key[t, 1:], eep[t], eer[t], q, w,
                        ee_weight=None if ee_weight is None else ee_weight[t])
        if ipopt is not None:
            q, st = ipopt(q, p, lb, ub)
        else:
            q_in = q
            q, st = solve_gn(prob, q_in, p, lb, ub, max_iter=cfg.max_iter if t else 50,
                             rel_tol=cfg.rel_tol)
            if not st.success:  # rare hard frames: keep iterating from where it stopped
                q, st = solve_gn(prob, q, p, lb, ub, max_iter=cfg.max_iter_hard,
                                 rel_tol=cfg.rel_tol)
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


def solver_targets(motion: Motion, binding: Binding, n_ee: int, sole_corners_m: Array,
                   cfg: RetargetConfig, skip_first: int = 0
                   ) -> tuple[Targets, NDArray[np.bool_], Array, tuple[float, float]]:
    """What the IK tracks: scaled, smoothed, contact-locked targets; the feet's contact flags;
    per-frame end-effector weights (heavier on soles in contact); jerk before/after smoothing."""
    dt = 1.0 / cfg.fps
    raw = build_targets(motion, binding, cfg.fps, skip_first, cfg.bone_mode == "aligned")
    tg = smooth_targets(raw, cfg)
    jerk = (post.mean_jerk(raw.key_pos_world_m, dt), post.mean_jerk(tg.key_pos_world_m, dt))
    tg, contact = _lock(tg, motion, binding, cfg, dt, sole_corners_m)
    ew = np.ones((len(tg.t_s), n_ee))
    for i, (e, _) in enumerate(_foot_indices(binding, cfg)):
        ew[contact[:, i], e] = cfg.contact_sole_weight
    return tg, contact, ew, jerk


def retarget_motion(motion: Motion, binding: Binding, prob: IkProblem, lim: RobotLimits,
                    sole_corners_m: Array, cfg: RetargetConfig, skip_first: int = 0
                    ) -> RetargetOutput:
    """Retarget one clip. sole_corners_m: (2, c, 3) sole outline points in each sole frame."""
    dt = 1.0 / cfg.fps
    tg, contact_in, ew, jerk = solver_targets(motion, binding, prob.n_ee, sole_corners_m, cfg,
                                              skip_first)
    x, fails, fps_solve = solve_sequence(prob, tg, lim, cfg, dt, ew)
    q = x[:, :prob.n_q]
    root_rot, root_pos = tg.root_rot, tg.root_pos_m
    if prob.n_root:  # refined root: R = R_src R(rho), p = p_src + R_src tau
        root_pos = root_pos + np.einsum("tab,tb->ta", root_rot, x[:, prob.n_q + 3:])
        root_rot = root_rot @ root_rotation(x[:, prob.n_q:prob.n_q + 3])
    fr, fp = fk_frames(prob.tree, q, root_rot, root_pos)
    errors = _target_errors(fr, fp, tg, prob.n_key)
    feet = _foot_indices(binding, cfg)
    sole_ids = [prob.n_key + e for e, _ in feet]
    lowest = _lowest_sole_points(fr[:, sole_ids], fp[:, sole_ids], sole_corners_m)
    # Contacts are those of the (locked) goals; the ground offset puts the lowest sole point of
    # the feet in contact on z = 0 and keeps every sole above the floor.
    contact = contact_in
    off = post.ground_offset(lowest.min(axis=1), np.asarray(contact.any(axis=1), dtype=bool),
                             cfg.ground_reach_tol_m)
    root_pos = root_pos + np.column_stack([np.zeros((len(off), 2)), off])
    fp = fp + np.column_stack([np.zeros((len(off), 2)), off])[:, None]
    lowest = lowest + off[:, None]
    out = RetargetOutput(tg.t_s, root_pos, root_rot, q, post.differentiate(q, dt),
                         post.differentiate(root_pos, dt),
                         post.angular_velocity_world(root_rot, dt), fp, contact, tg)
    out.quality = quality(out, lim, cfg, errors, jerk, fails, fps_solve, lowest, sole_ids)
    names = [k.role or k.robot for k in binding.key_joints[1:]]
    out.quality["key_joint_err_mean_by_key_m"] = {
        n: float(e) for n, e in zip(names, errors[0].mean(axis=0), strict=True)}
    at = (q <= lim.q_lower + 1e-6) | (q >= lim.q_upper - 1e-6)
    out.quality["at_position_limit_fraction"] = {
        n: float(f) for n, f in zip(lim.joint_names, at.mean(axis=0), strict=True) if f > 0.05}
    return out


def _target_errors(fr: Array, fp: Array, tg: Targets, n_key: int) -> tuple[Array, Array, Array]:
    """Key-joint and end-effector position errors [m] and EE rotation errors [rad], (T, k)."""
    kerr = np.linalg.norm(fp[:, :n_key] - tg.key_pos_world_m[:, 1:], axis=-1)
    perr = np.linalg.norm(fp[:, n_key:] - tg.ee_pos_world_m, axis=-1)
    rerr = rotation_angle(np.swapaxes(tg.ee_rot_world, -1, -2) @ fr[:, n_key:])
    return kerr, perr, rerr


def _lowest_sole_points(rot: Array, pos: Array, corners: Array) -> Array:
    """(T, 2) lowest world z of each sole's outline."""
    pts = pos[:, :, None] + np.einsum("tfab,fcb->tfca", rot, corners)
    return pts[..., 2].min(axis=2)


def quality(o: RetargetOutput, lim: RobotLimits, cfg: RetargetConfig,
            errors: tuple[Array, Array, Array], jerk: tuple[float, float], fails: int,
            fps_solve: float, lowest: Array, sole_ids: list[int]) -> dict[str, Any]:
    """Per-clip report. jerk_before/after: mean |d^3 p / dt^3| of the key-joint targets
    [m/s^3] before and after smoothing; joint_jerk_rad_s3: the same of the output joints."""
    dt = 1.0 / cfg.fps
    kerr, perr, rerr = errors
    vel = np.diff(o.q, axis=0) / dt
    vmax = lim.v_max * cfg.vel_limit_scale
    skate = [post.contact_slip_speed(o.frame_pos_world_m[:, s, :2], o.contact[:, i], dt)
             for i, s in enumerate(sole_ids)]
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
