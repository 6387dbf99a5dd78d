"""Rotations. The one place where the project's quaternion convention is defined.

Convention: quaternions are **scalar-first, (w, x, y, z)**, unit norm, Hamilton product, and
rotate column vectors actively (`v_world = R @ v_local`). MuJoCo uses the same order; pinocchio's
free-flyer uses (x, y, z, w): convert with `wxyz_to_xyzw` / `xyzw_to_wxyz` only.

Every function takes arrays with arbitrary leading batch dimensions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

_AXES = {"X": 0, "Y": 1, "Z": 2}


def axis_rotation(axis: str, angle_rad: Array) -> Array:
    """Rotation matrices about a principal axis ('X', 'Y' or 'Z'); shape (..., 3, 3)."""
    a = np.asarray(angle_rad, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    i = _AXES[axis.upper()]
    if i == 0:
        rows = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif i == 1:
        rows = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    else:
        rows = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def euler_to_matrix(angles_rad: Array, order: str) -> Array:
    """Intrinsic Euler angles to matrices, as BVH defines them.

    `order` lists the axes in channel order, e.g. "ZYX" for channels Zrotation Yrotation
    Xrotation; the result is R = R_Z(a0) @ R_Y(a1) @ R_X(a2). angles_rad: (..., 3) [rad].
    """
    angles_rad = np.asarray(angles_rad, dtype=np.float64)
    if len(order) != 3 or any(ch not in _AXES for ch in order.upper()):
        raise ValueError(f"bad Euler order {order!r}")
    out = axis_rotation(order[0], angles_rad[..., 0])
    for k in (1, 2):
        out = out @ axis_rotation(order[k], angles_rad[..., k])
    return out


def rpy_to_matrix(rpy: Array) -> Array:
    """URDF roll-pitch-yaw (fixed X, Y, Z axes) to a matrix: R = R_z(yaw) R_y(pitch) R_x(roll)."""
    rpy = np.asarray(rpy, dtype=np.float64)
    return euler_to_matrix(rpy[..., ::-1], "ZYX")


def axis_angle_to_matrix(axis: Array, angle_rad: Array) -> Array:
    """Rodrigues' formula for a unit axis (3,) or (..., 3) and angles (...); (..., 3, 3)."""
    axis = np.asarray(axis, dtype=np.float64)
    a = np.asarray(angle_rad, dtype=np.float64)[..., None, None]
    k = skew(axis)
    return np.eye(3) + np.sin(a) * k + (1.0 - np.cos(a)) * (k @ k)


def skew(v: Array) -> Array:
    """Cross-product matrices [v]_x of (..., 3) vectors; (..., 3, 3)."""
    v = np.asarray(v, dtype=np.float64)
    z = np.zeros_like(v[..., 0])
    rows = [[z, -v[..., 2], v[..., 1]], [v[..., 2], z, -v[..., 0]], [-v[..., 1], v[..., 0], z]]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def matrix_to_quat_wxyz(r: Array) -> Array:
    """Rotation matrices (..., 3, 3) to unit quaternions (..., 4) in (w, x, y, z), w >= 0."""
    r = np.asarray(r, dtype=np.float64)
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    # Shepperd's method: pick the largest of 4w^2, 4x^2, 4y^2, 4z^2 for numerical safety.
    cand = np.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22,
                     1 - m00 + m11 - m22, 1 - m00 - m11 + m22], axis=-1)
    best = np.argmax(cand, axis=-1)
    q = np.empty(r.shape[:-2] + (4,))
    t = np.sqrt(np.maximum(np.take_along_axis(cand, best[..., None], -1)[..., 0], 1e-300))
    d21, s21 = r[..., 2, 1] - r[..., 1, 2], r[..., 2, 1] + r[..., 1, 2]
    d02, s02 = r[..., 0, 2] - r[..., 2, 0], r[..., 0, 2] + r[..., 2, 0]
    d10, s10 = r[..., 1, 0] - r[..., 0, 1], r[..., 1, 0] + r[..., 0, 1]
    options = [
        np.stack([t, d21 / t, d02 / t, d10 / t], -1),
        np.stack([d21 / t, t, s10 / t, s02 / t], -1),
        np.stack([d02 / t, s10 / t, t, s21 / t], -1),
        np.stack([d10 / t, s02 / t, s21 / t, t], -1),
    ]
    for k in range(4):
        sel = best == k
        q[sel] = options[k][sel]
    q *= 0.5
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def quat_wxyz_to_matrix(q: Array) -> Array:
    """Unit quaternions (..., 4) in (w, x, y, z) to rotation matrices (..., 3, 3)."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def quat_mul(a: Array, b: Array) -> Array:
    """Hamilton product a * b of (w, x, y, z) quaternions."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def yaw_of(quat_wxyz: Array) -> Array:
    """Heading angle [rad] of the x axis projected on the ground, in (-pi, pi], (...,)."""
    w, x, y, z = (quat_wxyz[..., i] for i in range(4))
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def base_yaw(base_quat_wxyz: Array) -> Array:
    """Heading of a base trajectory (T, 4), unwrapped over time, (T,)."""
    return np.unwrap(yaw_of(base_quat_wxyz))


def quat_conj(q: Array) -> Array:
    """Conjugate (inverse of a unit quaternion), (w, x, y, z)."""
    return np.asarray(q, dtype=np.float64) * np.array([1.0, -1.0, -1.0, -1.0])


def slerp(q0: Array, q1: Array, t: Array) -> Array:
    """Spherical linear interpolation between (w, x, y, z) quaternions, shortest path."""
    q0, q1 = np.asarray(q0, dtype=np.float64), np.asarray(q1, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)[..., None]
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0, -q1, q1)
    dot = np.clip(np.abs(dot), -1.0, 1.0)
    theta = np.arccos(dot)
    sin_t = np.sin(theta)
    small = sin_t < 1e-9
    safe = np.where(small, 1.0, sin_t)
    w0 = np.where(small, 1.0 - t, np.sin((1.0 - t) * theta) / safe)
    w1 = np.where(small, t, np.sin(t * theta) / safe)
    out = w0 * q0 + w1 * q1
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def rotation_angle(r: Array) -> Array:
    """Angle [rad] of rotation matrices (..., 3, 3), in [0, pi]."""
    tr = np.trace(np.asarray(r, dtype=np.float64), axis1=-2, axis2=-1)
    return np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0))


def rotation_between(u: Array, v: Array) -> Array:
    """The smallest rotation taking direction u to direction v, both (3,); (3, 3)."""
    u = np.asarray(u, dtype=np.float64) / np.linalg.norm(u)
    v = np.asarray(v, dtype=np.float64) / np.linalg.norm(v)
    axis = np.cross(u, v)
    s, c = np.linalg.norm(axis), float(np.dot(u, v))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        perp = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
        return axis_angle_to_matrix(perp / np.linalg.norm(perp), np.array(np.pi))
    return axis_angle_to_matrix(axis / s, np.array(np.arctan2(s, c)))


def wxyz_to_xyzw(q: Array) -> Array:
    """(w, x, y, z) -> (x, y, z, w), e.g. for pinocchio's free-flyer configuration."""
    return np.roll(np.asarray(q, dtype=np.float64), -1, axis=-1)


def xyzw_to_wxyz(q: Array) -> Array:
    """(x, y, z, w) -> (w, x, y, z)."""
    return np.roll(np.asarray(q, dtype=np.float64), 1, axis=-1)
