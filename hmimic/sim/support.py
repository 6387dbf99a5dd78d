"""The support of the soles in contact and the capture point, batched for the env's reward.

The linear inverted pendulum's (instantaneous) capture point xi = c + v / w0, w0 = sqrt(g / h),
with c, v the whole-body centre of mass's ground position and velocity and h its height above
the soles, is where the CoP must go to bring the CoM to rest. It can only be there while it is
inside the support polygon of the soles in contact; outside it the pendulum diverges unless
the robot steps (or spins its trunk). `excursion_m` is its distance outside that polygon: 0
when the state is captured. The standing analysis of the same model is hmimic.eval.capture.

Each sole's footprint is a rectangle in its own frame (`sole_rectangles`, from the collision
geoms at the stand pose), placed in the world by the sole's position and heading each step.
Pure functions of arrays, except `sole_rectangles`, which reads a MuJoCo model.
"""

from __future__ import annotations

from functools import lru_cache
from itertools import combinations

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.sim.model import geom_footprint_xy

Array = NDArray[np.float64]
GRAVITY_M_S2 = 9.81


def capture_point_xy(com_world: Array, com_vel_world: Array, height_m: Array,
                     min_height_m: float = 0.1) -> Array:
    """(N, 2) xi = c_xy + v_xy / w0 with w0 = sqrt(g / h), h floored at `min_height_m`."""
    w0 = np.sqrt(GRAVITY_M_S2 / np.maximum(height_m, min_height_m))
    return com_world[:, :2] + com_vel_world[:, :2] / w0[:, None]


def footprint_world(sole_xy: Array, sole_xaxis_world: Array, rect_local_xy: Array) -> Array:
    """(N, feet * 4, 2) world corners of each sole's rectangle: `sole_xy` (N, feet, 2),
    `sole_xaxis_world` (N, feet, 3) the sole frame's x axis (its heading is its ground
    projection), `rect_local_xy` (feet, 4, 2) corners in the sole frame."""
    yaw = np.arctan2(sole_xaxis_world[..., 1], sole_xaxis_world[..., 0])  # (N, feet)
    c, s = np.cos(yaw)[..., None], np.sin(yaw)[..., None]
    x, y = rect_local_xy[None, :, :, 0], rect_local_xy[None, :, :, 1]
    pts = np.stack([c * x - s * y, s * x + c * y], axis=-1) + sole_xy[:, :, None, :]
    return pts.reshape(len(sole_xy), -1, 2)


def _segment_distance(p: Array, a: Array, b: Array) -> Array:
    """(N, S) distance from points p (N, 1, 2) to segments a-b (N, S, 2)."""
    ab, ap = b - a, p - a
    t = np.clip(np.sum(ap * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-18), 0, 1)
    return np.linalg.norm(ap - t[..., None] * ab, axis=-1)


def _cross(o: Array, a: Array, b: Array) -> Array:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) \
        - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


@lru_cache(maxsize=8)
def _tuples(k: int, r: int) -> tuple[NDArray[np.intp], ...]:
    """The index arrays of all r-subsets of range(k), one array per position."""
    return tuple(np.array(x, dtype=np.intp) for x in zip(*combinations(range(k), r),
                                                          strict=True))


def hull_distance(point_xy: Array, pts_xy: Array, valid: NDArray[np.bool_]) -> Array:
    """(N,) distance from each point (N, 2) to the convex hull of its valid points (N, K, 2),
    0 inside. Outside, the nearest point of the hull lies on a segment between two of the
    points, so the distance is the least over all pairs; inside means inside one of the
    triangles the points span (Caratheodory). Rows without a valid point give inf."""
    k = pts_xy.shape[1]
    p = point_xy[:, None, :]
    i, j = _tuples(k, 2)
    seg = _segment_distance(p, pts_xy[:, i], pts_xy[:, j])
    seg = np.where(valid[:, i] & valid[:, j], seg, np.inf)
    single = np.where(valid, np.linalg.norm(pts_xy - p, axis=-1), np.inf)
    dist = np.minimum(seg.min(axis=1), single.min(axis=1))
    a, b, c = _tuples(k, 3)
    pa, pb, pc = pts_xy[:, a], pts_xy[:, b], pts_xy[:, c]
    d1, d2, d3 = _cross(pa, pb, p), _cross(pb, pc, p), _cross(pc, pa, p)
    inside = ((d1 >= 0) & (d2 >= 0) & (d3 >= 0)) | ((d1 <= 0) & (d2 <= 0) & (d3 <= 0))
    inside &= np.abs(_cross(pa, pb, pc)) > 1e-12  # a degenerate triangle holds nothing
    inside &= valid[:, a] & valid[:, b] & valid[:, c]
    return np.where(inside.any(axis=1), 0.0, dist)


def excursion_m(xi_xy: Array, corners_xy: Array, contact: NDArray[np.bool_],
                corners_per_foot: int = 4) -> Array:
    """(N,) distance [m] of the capture point outside the support of the soles in contact
    (`contact` (N, feet)); with no sole in contact (a flight phase), of both soles."""
    none = ~contact.any(axis=1, keepdims=True)
    use = np.repeat(contact | none, corners_per_foot, axis=1)
    return hull_distance(xi_xy, corners_xy, use)


def sole_rectangles(model: mujoco.MjModel, qpos: Array, sole_sites: tuple[int, int],
                    geoms: tuple[list[int], list[int]]) -> Array:
    """(2, 4, 2) each sole's footprint as the bounding rectangle, in its site's frame, of its
    collision geoms' ground-plane footprint points at `qpos` (hmimic.sim.model)."""
    d = mujoco.MjData(model)
    d.qpos[:] = qpos
    mujoco.mj_forward(model, d)
    out = np.zeros((2, 4, 2))
    for f, (site, gs) in enumerate(zip(sole_sites, geoms, strict=True)):
        x_axis = d.site_xmat[site].reshape(3, 3)[:, 0]
        yaw = np.arctan2(x_axis[1], x_axis[0])
        rot = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])  # world->sole
        pts = np.array([p for g in gs for p in geom_footprint_xy(model, d, g)])
        local = (pts - d.site_xpos[site][:2]) @ rot.T
        lo, hi = local.min(axis=0), local.max(axis=0)
        out[f] = [[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]]
    return out
