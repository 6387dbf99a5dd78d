"""Post-processing: resampling (linear / slerp), zero-lag smoothing, finite-difference
velocities, jerk, foot-contact labels, foot locking and ground alignment. Pure array functions."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hmimic.skeleton.rotations import (
    matrix_to_quat_wxyz,
    quat_conj,
    quat_mul,
    quat_wxyz_to_matrix,
    slerp,
)

Array = NDArray[np.float64]


def resample_times(n_frames: int, fps_in: float, fps_out: float) -> Array:
    """Output sample times [s] covering the input clip (last input frame included if on grid)."""
    duration = (n_frames - 1) / fps_in
    n_out = int(np.floor(duration * fps_out + 1e-9)) + 1
    return np.arange(n_out) / fps_out


def resample_linear(x: Array, fps_in: float, t_out: Array) -> Array:
    """Linear interpolation of (F, ...) samples at t_out [s]."""
    x = np.asarray(x, dtype=np.float64)
    u = np.clip(t_out * fps_in, 0, x.shape[0] - 1)
    i0 = np.minimum(np.floor(u).astype(int), x.shape[0] - 2) if x.shape[0] > 1 else np.zeros(
        len(u), dtype=int)
    if x.shape[0] == 1:
        return np.repeat(x, len(u), axis=0)
    w = (u - i0).reshape((-1,) + (1,) * (x.ndim - 1))
    return (1 - w) * x[i0] + w * x[i0 + 1]


def resample_rotations(rot: Array, fps_in: float, t_out: Array) -> Array:
    """Slerp of rotation matrices (F, ..., 3, 3) at t_out [s]; returns matrices."""
    q = matrix_to_quat_wxyz(rot)
    if rot.shape[0] == 1:
        return np.repeat(rot, len(t_out), axis=0)
    u = np.clip(t_out * fps_in, 0, rot.shape[0] - 1)
    i0 = np.minimum(np.floor(u).astype(int), rot.shape[0] - 2)
    w = (u - i0).reshape((-1,) + (1,) * (q.ndim - 2))
    return quat_wxyz_to_matrix(slerp(q[i0], q[i0 + 1], np.broadcast_to(w, q[i0].shape[:-1])))


def ema(x: Array, alpha: float) -> Array:
    """Causal exponential moving average along axis 0 (the paper's smoothing): y_t = a x_t +
    (1 - a) y_{t-1}. alpha = 1 leaves the signal unchanged."""
    y = np.array(x, dtype=np.float64, copy=True)
    for t in range(1, len(y)):
        y[t] = alpha * y[t] + (1 - alpha) * y[t - 1]
    return y


def ema_zero_lag(x: Array, alpha: float) -> Array:
    """Forward-backward EMA: no phase lag. A convex combination of the inputs at every step, so
    it keeps values inside box bounds and differences inside velocity bounds."""
    return ema(ema(x, alpha)[::-1], alpha)[::-1]


def smooth_rotations(rot: Array, smooth) -> Array:
    """Smooth rotation matrices (F, ..., 3, 3) by filtering hemisphere-aligned quaternions."""
    q = matrix_to_quat_wxyz(rot)
    for t in range(1, len(q)):  # keep consecutive quaternions on the same hemisphere
        flip = np.sum(q[t] * q[t - 1], axis=-1) < 0
        q[t][flip] *= -1
    q = smooth(q)
    return quat_wxyz_to_matrix(q / np.linalg.norm(q, axis=-1, keepdims=True))


def differentiate(x: Array, dt: float) -> Array:
    """Finite-difference velocity (central inside, one-sided at the ends) along axis 0."""
    if len(x) < 2:
        return np.zeros_like(x)
    return np.gradient(x, dt, axis=0)


def angular_velocity_world(rot: Array, dt: float) -> Array:
    """World-frame angular velocity (F, 3) [rad/s] of a rotation sequence (F, 3, 3)."""
    q = matrix_to_quat_wxyz(rot)
    if len(q) < 2:
        return np.zeros((len(q), 3))
    dq = quat_mul(q[1:], quat_conj(q[:-1]))
    dq = np.where(dq[:, :1] < 0, -dq, dq)
    ang = 2 * np.arctan2(np.linalg.norm(dq[:, 1:], axis=1), dq[:, 0])
    axis = dq[:, 1:] / np.maximum(np.linalg.norm(dq[:, 1:], axis=1, keepdims=True), 1e-12)
    w = axis * (ang / dt)[:, None]
    out = np.empty((len(q), 3))
    out[0], out[-1] = w[0], w[-1]
    out[1:-1] = 0.5 * (w[1:] + w[:-1])
    return out


def mean_jerk(x: Array, dt: float) -> float:
    """Mean absolute third derivative along axis 0 (units of x per s^3)."""
    if len(x) < 4:
        return 0.0
    return float(np.mean(np.abs(np.diff(x, n=3, axis=0))) / dt**3)


def floor_height(lowest_z: Array, window_m: float) -> float:
    """The floor under a clip: the lower edge of the `window_m`-wide height band that holds the
    most frames of the lowest sole point (the stance height). A low percentile would instead
    follow the few frames where a scaled, strongly pitched foot dips its toe below the stance
    floor (a deep crouch), lifting every stance above the contact threshold."""
    z = np.sort(np.asarray(lowest_z, dtype=float))
    counts = np.searchsorted(z, z + window_m, side="right") - np.arange(len(z))
    return float(z[int(np.argmax(counts))])


def floor_line(lowest_z: Array, travel_m: Array, window: int, band_m: float) -> Array:
    """(F,) floor height under a clip whose floor may tilt: a line in the distance travelled,
    fitted through the lowest sole point of each `window`-frame chunk (a foot is down at
    least once in every chunk of a walk or a run), plus the stance band of floor_height over
    what is left. Clips shorter than two windows, or travelling less than a metre, get a
    level floor (floor_height). CMU 07_12's floor rises about 1 degree, 7 cm over its walk: a
    level floor reads its last steps as flight."""
    z = np.asarray(lowest_z, dtype=float)
    s = np.asarray(travel_m, dtype=float)
    window = max(int(window), 1)
    starts = [a for a in range(0, len(z), window) if len(z) - a >= window // 2]
    idx = np.array([a + int(np.argmin(z[a:a + window])) for a in starts], dtype=int)
    slope, icpt = 0.0, 0.0
    if len(z) >= 2 * window and np.ptp(s[idx]) >= 1.0:
        slope, icpt = np.polyfit(s[idx], z[idx], 1)
    line = icpt + slope * s
    return line + floor_height(z - line, band_m)


def contact_labels(points: Array, dt: float, floor_z: float | Array, height_m: float,
                   speed_m_s: float) -> NDArray[np.bool_]:
    """(F,) bool: a foot in contact. points: (F, 3) one sole point or (F, k, 3) several points
    of one foot (e.g. the source's ankle and toe joints: the heel rests at a strike, the ball
    at toe-off). In contact: the lowest point within height_m of the floor and the slowest
    point slower than speed_m_s horizontally; contact runs and swings shorter than 3 frames
    are dropped (filled)."""
    pts = np.asarray(points, dtype=np.float64)
    pts = pts[:, None] if pts.ndim == 2 else pts
    speed = np.linalg.norm(differentiate(pts[..., :2], dt), axis=-1).min(axis=1)
    raw = (pts[..., 2].min(axis=1) - floor_z < height_m) & (speed < speed_m_s)
    return ~debounce(~debounce(raw, 3), 3)


def contact_slip_speed(xy: Array, contact: NDArray[np.bool_], dt: float) -> Array:
    """Horizontal speeds [m/s] between consecutive frames that are both in contact."""
    both = contact[1:] & contact[:-1]
    return np.linalg.norm(np.diff(xy, axis=0), axis=1)[both] / dt


def debounce(contact: NDArray[np.bool_], min_frames: int) -> NDArray[np.bool_]:
    """Drop contact runs shorter than min_frames."""
    out = contact.copy()
    for a, b in contact_segments(contact):
        if b - a < min_frames:
            out[a:b] = False
    return out


def contact_segments(contact: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """[start, end) index ranges of runs of True."""
    edges = np.diff(np.concatenate([[0], contact.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def lock_feet(track: Array, contact: NDArray[np.bool_], floor_z: float | Array,
              ramp_frames: int = 0) -> Array:
    """Per-frame correction (F, 3) during each contact run: the sole's horizontal position is
    held at its mean over the run (no skating) and its lowest point is put on the floor. With
    ramp_frames > 0 the correction fades in over that many frames before each run and out
    after it (linearly), so the goal does not jump at touchdown and take-off.

    track: (F, 3) horizontal sole position and the height of its lowest point; floor_z a
    height or one per frame."""
    corr = np.zeros_like(track)
    floor = np.broadcast_to(np.asarray(floor_z, dtype=float), (len(track),))
    runs = contact_segments(contact)
    for a, b in runs:
        corr[a:b, :2] = track[a:b, :2].mean(axis=0) - track[a:b, :2]
        corr[a:b, 2] = floor[a:b] - track[a:b, 2]
    if ramp_frames > 0 and runs:
        idx = np.flatnonzero(contact)
        for t in np.flatnonzero(~contact):  # fade toward the nearest contact frame's value
            near = idx[np.argmin(np.abs(idx - t))]
            d = abs(int(near) - int(t))
            if d <= ramp_frames:
                corr[t] = (1.0 - d / (ramp_frames + 1)) * corr[near]
    return corr


def ground_offset(lowest_z: Array, contact_any: NDArray[np.bool_],
                  reach_tol_m: float | None = None, window: int = 25) -> Array:
    """Vertical root offset (F,) that puts the lowest sole point on z = 0 while a foot is in
    contact, interpolates between contacts, and never lets a sole go below the floor.

    With reach_tol_m, contact frames whose offset differs from the running median of the
    contact frames' offsets (over `window` of them) by more than that are left out: there the
    IK could not bring the sole to its held goal (a run's toe-off, where the human's heel
    rises on a toe the robot has not got), and following it would drop the pelvis by the
    shortfall for a frame or two."""
    f = len(lowest_z)
    idx = np.flatnonzero(contact_any)
    if reach_tol_m is not None and len(idx) > 2:
        v = -lowest_z[idx]
        h = window // 2
        med = np.array([np.median(v[max(0, j - h):j + h + 1]) for j in range(len(idx))])
        keep = np.abs(v - med) <= reach_tol_m
        idx = idx[keep] if keep.any() else idx
    if len(idx) == 0:
        off = np.full(f, -float(np.min(lowest_z)))
    else:
        off = np.interp(np.arange(f), idx, -lowest_z[idx])
    return np.maximum(off, -lowest_z)
