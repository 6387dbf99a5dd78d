"""Gait metrics from body trajectories and contact masks.

Two contact rules. The simulated robot's (`force_contact`, issue 39): a foot is in stance while
its sole sensor's vertical force exceeds `stance_force_n` (20 N). A reference clip has no
forces, so its rule is kinematic (`kinematic_contact`): the sole point less than
`max_height_m` above the ground *and* slower than `max_speed_m_s` horizontally. Under both a
swing counts only if it lasts at least `min_swing_s`, so that chatter is not a step.

Everything here takes arrays sampled at a fixed step `dt_s` (policy rate for the robot, clip
rate for the reference): sole positions in the world (T, 2, 3) with the left foot first, base
position (T, 3) and base quaternion (T, 4), (w, x, y, z) as everywhere in hmimic.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.spaces import projected_gravity
from hmimic.skeleton.rotations import base_yaw, yaw_of  # noqa: F401  (re-exported)

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]


@dataclass(frozen=True)
class ContactRule:
    max_height_m: float = 0.06  # the sole point rises ~5 cm at heel-off with the toe down
    max_speed_m_s: float = 0.3
    min_swing_s: float = 0.06
    # the simulated robot's rule (force_contact): a sole is in stance while its contact
    # sensor's vertical force exceeds this; swings shorter than min_swing_s are chatter
    stance_force_n: float = 20.0
    # gaits by the share of time with neither foot in stance (by force on the robot): walk
    # below walk_flight_max, run from run_flight_min, "mixed" between; reference clips by the
    # kinematic rule, whose heel-strike/toe-off edges read as ~7 % flight in the CMU walk
    walk_flight_max: float = 0.05
    run_flight_min: float = 0.20
    kinematic_flight_run_fraction: float = 0.25
    # the kinematic rule's speed threshold grows with the motion: max(max_speed_m_s, this x the
    # clip's speed). A running foot lands at 1-1.5 m/s and slows to rest over 2-4 frames at
    # 50 Hz, so 0.3 m/s split each stance (CMU 35_24: 10-19 % duty, 1.18 m strides at 2.97
    # m/s); at walking speeds the threshold stays 0.3-0.37 m/s
    speed_fraction: float = 0.35

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


DEFAULT_RULE = ContactRule()


def mask_runs(mask: NDArray[np.bool_]) -> list[tuple[int, int, bool]]:
    """(start, end_exclusive, value) of the runs of equal values in a 1-d mask."""
    if len(mask) == 0:
        return []
    edges = np.flatnonzero(np.diff(mask.astype(np.int8))) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [len(mask)]])
    return [(int(s), int(e), bool(mask[s])) for s, e in zip(starts, ends, strict=True)]


def horizontal_speed(pos_world_m: Array, dt_s: float) -> Array:
    """|d(x, y)/dt| by central differences, (T, ...) -> (T, ...)."""
    if len(pos_world_m) < 2:
        return np.zeros(pos_world_m.shape[:-1])
    v = np.gradient(pos_world_m[..., :2], dt_s, axis=0)
    return np.linalg.norm(v, axis=-1)


def fill_short_swings(contact: Mask, dt_s: float, min_swing_s: float) -> Mask:
    """Interior swings shorter than min_swing_s become contact (one foot, (T,))."""
    out = contact.copy()
    for s, e, val in mask_runs(contact):
        interior = s > 0 and e < len(contact)
        if not val and interior and (e - s) * dt_s < min_swing_s - 1e-9:
            out[s:e] = True
    return out


def kinematic_contact(sole_pos_world_m: Array, dt_s: float, rule: ContactRule = ContactRule(),
                      ground_height_m: Array | float = 0.0, speed_m_s: float = 0.0) -> Mask:
    """(T, 2) contact mask of both feet by the height-and-speed rule; `speed_m_s`, the
    motion's mean speed, raises the speed threshold (rule.speed_fraction)."""
    h = sole_pos_world_m[..., 2] - ground_height_m
    v_max = max(rule.max_speed_m_s, rule.speed_fraction * abs(speed_m_s))
    raw = (h < rule.max_height_m) & (horizontal_speed(sole_pos_world_m, dt_s) < v_max)
    return np.stack([fill_short_swings(raw[:, f], dt_s, rule.min_swing_s) for f in range(2)],
                    axis=1)


def trunk_pitch(base_quat_wxyz: Array) -> Array:
    """Forward lean of the base [rad] (positive: leaning forward), from gravity in its frame."""
    g = projected_gravity(base_quat_wxyz)
    return np.arctan2(g[:, 0], -g[:, 2])


def heading_speed(base_pos_m: Array, base_quat_wxyz: Array, dt_s: float) -> tuple[Array, Array]:
    """Instantaneous base speed along its own heading and along world x, (T,) each."""
    v = np.gradient(base_pos_m[:, :2], dt_s, axis=0) if len(base_pos_m) > 1 else \
        np.zeros((len(base_pos_m), 2))
    yaw = base_yaw(base_quat_wxyz)
    along = v[:, 0] * np.cos(yaw) + v[:, 1] * np.sin(yaw)
    return along, v[:, 0]


def _touchdowns(c: Mask) -> NDArray[np.int64]:
    """Frames where a swing ends (contact begins after at least one non-contact frame)."""
    return np.flatnonzero(c[1:] & ~c[:-1]) + 1


def _frequency(td: NDArray[np.int64], n_frames: int, dt_s: float) -> float:
    if len(td) >= 2:
        return float((len(td) - 1) / ((td[-1] - td[0]) * dt_s))
    return float(len(td) / max(n_frames * dt_s, 1e-9))


def _swing_peaks(c: Mask, h: Array) -> list[float]:
    return [float(h[s:e].max()) for s, e, val in mask_runs(c) if not val and s > 0 and e < len(c)]


STANCE_PARTS = ("early", "mid", "late")


def stance_phase_slip(contact: Mask, speed: Array, parts: int = len(STANCE_PARTS)) -> Array:
    """(parts,) one foot's mean horizontal speed over equal parts of its stances (interior
    contact runs of at least `parts` frames): where in stance it slides (a skid at touchdown,
    a drag mid-stance, a spin at push-off). NaN where no stance qualifies."""
    sums, counts = np.zeros(parts), np.zeros(parts)
    for s, e, val in mask_runs(contact):
        if val and s > 0 and e < len(contact) and e - s >= parts:
            part = np.arange(e - s) * parts // (e - s)
            np.add.at(sums, part, speed[s:e])
            np.add.at(counts, part, 1)
    return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def foot_metrics(contact: Mask, sole_pos_world_m: Array, dt_s: float,
                 ground_height_m: Array | float = 0.0) -> dict[str, float]:
    """Per-foot step frequency [Hz], stride [m], peak swing clearance [m], stance slip [m/s]
    (over all contact frames, and by third of the interior stances)."""
    out: dict[str, float] = {}
    h_all = sole_pos_world_m[..., 2] - ground_height_m
    speed = horizontal_speed(sole_pos_world_m, dt_s)
    for f, side in enumerate(("l", "r")):
        c, p, h = contact[:, f], sole_pos_world_m[:, f], h_all[:, f]
        td = _touchdowns(c)
        strides = np.linalg.norm(np.diff(p[td, :2], axis=0), axis=1) if len(td) > 1 else []
        peaks = _swing_peaks(c, h)
        out[f"step_freq_hz_{side}"] = _frequency(td, len(c), dt_s)
        out[f"stride_m_{side}"] = float(np.mean(strides)) if len(strides) else float("nan")
        out[f"clearance_m_{side}"] = float(np.mean(peaks)) if peaks else 0.0
        out[f"slip_m_s_{side}"] = float(speed[c, f].mean()) if c.any() else float("nan")
        for part, v in zip(STANCE_PARTS, stance_phase_slip(c, speed[:, f]), strict=True):
            out[f"slip_{part}_m_s_{side}"] = float(v)
        out[f"duty_{side}"] = float(c.mean())
        out[f"steps_{side}"] = float(len(td))
    return out


def alternating_steps(contact: Mask, sole_pos_world_m: Array, dt_s: float
                      ) -> tuple[float, float, int]:
    """Per-foot step frequency [Hz] and stride [m] from the steps between alternating
    touchdowns (a left touchdown, then a right one, ...): frequency 1 / (2 x mean step time),
    stride 2 x mean distance between the two touchdown points, and the number of steps. For
    windows too short for two touchdowns of each foot (the run clips: 0.4-1.6 s)."""
    td = sorted((int(t), f) for f in (0, 1) for t in _touchdowns(contact[:, f]))
    pairs = [(a, b) for a, b in zip(td, td[1:], strict=False) if a[1] != b[1] and b[0] > a[0]]
    if not pairs:
        return float("nan"), float("nan"), 0
    times = [(t1 - t0) * dt_s for (t0, _), (t1, _) in pairs]
    lengths = [float(np.linalg.norm(sole_pos_world_m[t1, f1, :2] - sole_pos_world_m[t0, f0, :2]))
               for (t0, f0), (t1, f1) in pairs]
    return 0.5 / float(np.mean(times)), 2.0 * float(np.mean(lengths)), len(pairs)


def midstance_knee(contact: Mask, q_knees: Array) -> float:
    """Mean knee flexion [rad] at the middle frame of each interior stance of each foot:
    `q_knees` (T, 2), the left and right knee angles (the paper's "straight-leg" walking)."""
    vals = [float(q_knees[(s + e - 1) // 2, f]) for f in range(2)
            for s, e, val in mask_runs(contact[:, f]) if val and s > 0 and e < len(contact)]
    return float(np.mean(vals)) if vals else float("nan")


def force_and_power_metrics(sole_force_z_n: Array, contact: Mask, body_weight_n: float,
                            joint_torque_nm: Array | None = None, qvel: Array | None = None,
                            speed_m_s: float = 0.0) -> dict[str, float]:
    """Peak vertical sole force per stance (interior and edge stances alike) as a multiple of
    body weight, averaged over stances; and, given the joints' torque and speed (T, n), the
    mean absolute mechanical power of the actuators and the cost of transport P / (m g v)
    (NaN below 0.1 m/s, where it has no meaning)."""
    peaks = [float(sole_force_z_n[s:e, f].max()) for f in range(2)
             for s, e, val in mask_runs(contact[:, f]) if val]
    out = {"peak_force_bw": float(np.mean(peaks)) / body_weight_n if peaks else float("nan")}
    if joint_torque_nm is not None and qvel is not None:
        power = float(np.abs(joint_torque_nm * qvel).sum(axis=1).mean())
        out["power_w"] = power
        out["cost_of_transport"] = (power / (body_weight_n * speed_m_s) if speed_m_s >= 0.1
                                    else float("nan"))
    return out


def contact_slip_metrics(contact_speed_m_s: Array, c: Mask) -> dict[str, float]:
    """The simulated feet's slip: the speed of each foot's own material at its MuJoCo contacts,
    weighted by normal force (T, 2) (hmimic.sim.contacts; NaN: no contact), over the stance
    frames `c` (T, 2) (the force rule's), overall and over the last third of the stances
    (push-off), both feet averaged. A heel or toe roll is no slip by this measure: the foot
    turns about its contact edge, where its material is at rest, though the sole centre (the
    kinematic `slip_m_s`) moves."""
    overall, late = [], []
    for f in range(2):
        v = contact_speed_m_s[:, f]
        on = c[:, f] & np.isfinite(v)
        if on.any():
            overall.append(float(v[on].mean()))
        part = stance_phase_slip(on, np.nan_to_num(v))[-1]
        if np.isfinite(part):
            late.append(float(part))
    return {"contact_slip_m_s": float(np.mean(overall)) if overall else float("nan"),
            "contact_slip_late_m_s": float(np.mean(late)) if late else float("nan")}


def step_asymmetry(contact: Mask, sole_pos_world_m: Array, yaw: Array, dt_s: float
                   ) -> tuple[float, float]:
    """Left-right asymmetry of the steps, |L - R| / mean(L, R), of the step times and of the
    step lengths (0: symmetric; a limp reads > 0). A left step ends at a left touchdown and
    begins at the right touchdown before it; its length is the left sole's lead over the right
    one along the base heading at touchdown. A touchdown that ends a swing the window began
    in does not count. NaN with fewer than two steps on a side."""
    td = sorted((int(t), f) for f in (0, 1) for t in _touchdowns(contact[:, f])
                if contact[:t, f].any())  # a swing seen from its start: not the window's edge
    times: tuple[list[float], list[float]] = ([], [])
    lengths: tuple[list[float], list[float]] = ([], [])
    for (t0, f0), (t1, f1) in zip(td, td[1:], strict=False):
        if f0 == f1:  # two touchdowns of one foot: no alternating step between them
            continue
        heading = np.array([np.cos(yaw[t1]), np.sin(yaw[t1])])
        times[f1].append((t1 - t0) * dt_s)
        lengths[f1].append(float((sole_pos_world_m[t1, f1, :2] -
                                  sole_pos_world_m[t1, f0, :2]) @ heading))
    return _symmetry_index(times), _symmetry_index(lengths)


def _symmetry_index(per_side: tuple[list[float], list[float]]) -> float:
    if min(len(per_side[0]), len(per_side[1])) < 2:
        return float("nan")
    a, b = float(np.mean(per_side[0])), float(np.mean(per_side[1]))
    return abs(a - b) / max(0.5 * abs(a + b), 1e-9)


def _heading_drift_and_sway(yaw: Array, dt_s: float) -> tuple[float, float]:
    """The heading's drift (slope of a line fit, robust to the pelvis' sway) [deg/s] and its
    sway about that line (half the 5-95 percentile range) [deg]: a human pelvis turns a few
    degrees each way within a stride."""
    if (len(yaw) - 1) * dt_s <= 0.1:
        return 0.0, 0.0
    t = np.arange(len(yaw)) * dt_s
    slope, icpt = np.polyfit(t, yaw, 1)
    res = np.degrees(yaw - (slope * t + icpt))
    return float(np.degrees(slope)), float((np.percentile(res, 95) - np.percentile(res, 5)) / 2)


def stance_metrics(c: Mask, sole_pos_world_m: Array, dt_s: float,
                   ground_height_m: Array | float = 0.0) -> dict[str, float]:
    """What a contact mask says alone: the per-foot numbers of foot_metrics, their means over
    both feet, double support and flight (the part of gait_metrics that depends on stance)."""
    m = foot_metrics(c, sole_pos_world_m, dt_s, ground_height_m)
    for k in ("step_freq_hz", "stride_m", "clearance_m", "slip_m_s", "duty",
              *(f"slip_{part}_m_s" for part in STANCE_PARTS)):
        pair = [v for v in (m[f"{k}_l"], m[f"{k}_r"]) if np.isfinite(v)]  # mean of both feet
        m[k] = float(np.mean(pair)) if pair else float("nan")
    if min(m["steps_l"], m["steps_r"]) < 2:  # no full stride of each foot in the window
        freq, stride, n_steps = alternating_steps(c, sole_pos_world_m, dt_s)
        if n_steps:
            m["step_freq_hz"], m["stride_m"] = freq, stride
    m["double_support"] = float((c[:, 0] & c[:, 1]).mean())
    m["flight"] = float((~c[:, 0] & ~c[:, 1]).mean())
    return m


def gait_metrics(sole_pos_world_m: Array, base_pos_m: Array, base_quat_wxyz: Array,
                 dt_s: float, rule: ContactRule = ContactRule(),
                 ground_height_m: Array | float = 0.0,
                 contact: Mask | None = None) -> dict[str, float]:
    """Every gait number of one trajectory window (both feet averaged where it says `mean`)."""
    c = kinematic_contact(sole_pos_world_m, dt_s, rule, ground_height_m) if contact is None \
        else contact
    m = stance_metrics(c, sole_pos_world_m, dt_s, ground_height_m)
    along, world_x = heading_speed(base_pos_m, base_quat_wxyz, dt_s)
    yaw = base_yaw(base_quat_wxyz)
    m["speed_heading_m_s"] = float(along.mean())
    m["speed_world_x_m_s"] = float(world_x.mean())
    m["yaw_rate_deg_s"], m["yaw_sway_deg"] = _heading_drift_and_sway(yaw, dt_s)
    m["step_time_asym"], m["step_length_asym"] = step_asymmetry(c, sole_pos_world_m, yaw, dt_s)
    m["base_height_m"] = float(np.mean(base_pos_m[:, 2] - np.mean(ground_height_m)))
    m["trunk_pitch_deg"] = float(np.degrees(trunk_pitch(base_quat_wxyz)).mean())
    m["gait"] = classify_gait(m, rule)  # type: ignore[assignment]
    return m


def classify_gait(m: dict[str, float], rule: ContactRule = DEFAULT_RULE) -> str:
    """stand (no steps), else by the share of flight: with the force sensors' `flight_force`
    (the robot) walk below rule.walk_flight_max, run from rule.run_flight_min, mixed between;
    without (a reference clip) run above the kinematic threshold, else walk."""
    if m["steps_l"] + m["steps_r"] == 0:
        return "stand"
    if "flight_force" in m:
        f = m["flight_force"]
        return "walk" if f < rule.walk_flight_max else "run" if f >= rule.run_flight_min \
            else "mixed"
    return "run" if m["flight"] > rule.kinematic_flight_run_fraction else "walk"


def force_contact(sole_force_z_n: Array, dt_s: float, rule: ContactRule = DEFAULT_RULE) -> Mask:
    """(T, 2) stance of both simulated feet: vertical sole force above rule.stance_force_n,
    swings shorter than rule.min_swing_s filled (chatter at touchdown is not a step)."""
    raw = sole_force_z_n > rule.stance_force_n
    return np.stack([fill_short_swings(raw[:, f], dt_s, rule.min_swing_s) for f in range(2)],
                    axis=1)


def per_cycle_speed(contact: Mask, along: Array, dt_s: float) -> tuple[Array, Array]:
    """Mean heading speed over each left-foot gait cycle: (cycle mid time [s], speed [m/s])."""
    td = _touchdowns(contact[:, 0])
    if len(td) < 2:
        return np.zeros(0), np.zeros(0)
    mids = 0.5 * (td[1:] + td[:-1]) * dt_s
    speeds = np.array([along[a:b].mean() for a, b in zip(td[:-1], td[1:], strict=True)])
    return mids.astype(np.float64), speeds.astype(np.float64)
