"""Terrain added to the model: flat floor (default), stairs, rough patches. Static boxes in the
model's terrain body (see hmimic.sim.model), so contacts with them count as floor contacts.

`terrain_boxes` lists the boxes (centre, half sizes) for `terrain_height`, the ground height
under a point: the style feature's base height is the base's height above the ground directly
under it, so it means the same on stairs as on flat ground.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.sim.model import FLOOR_CONTYPE, ROBOT_CONTYPE, TERRAIN_BODY
from hmimic.sim.xp import array_namespace

Array = NDArray[np.float64]


def _box(spec: mujoco.MjSpec, name: str, pos, half) -> None:
    g = spec.body(TERRAIN_BODY).add_geom()
    g.name, g.type = name, mujoco.mjtGeom.mjGEOM_BOX
    g.pos, g.size = list(pos), list(half)
    g.contype, g.conaffinity = FLOOR_CONTYPE, ROBOT_CONTYPE
    g.rgba = [0.6, 0.6, 0.65, 1]


def add_stairs(spec: mujoco.MjSpec, step_height_m: float = 0.05, step_depth_m: float = 0.3,
               n_steps: int = 6, start_x_m: float = 1.0, width_m: float = 4.0) -> None:
    """A flight of n_steps up, a landing, and n_steps down, along +X (see stairs_layout)."""
    lay = stairs_layout(step_height_m, step_depth_m, n_steps, start_x_m)
    top = lay["top_m"]
    for i in range(n_steps):
        h = (i + 1) * step_height_m
        _box(spec, f"stair_up_{i}", (start_x_m + (i + 0.5) * step_depth_m, 0, h / 2),
             (step_depth_m / 2, width_m / 2, h / 2))
    landing = lay["landing_start_x_m"]
    _box(spec, "stair_landing", (landing + step_depth_m, 0, top / 2),
         (step_depth_m, width_m / 2, top / 2))
    down = lay["landing_end_x_m"]
    for i in range(n_steps):
        h = top - (i + 1) * step_height_m
        if h > 0:
            _box(spec, f"stair_down_{i}", (down + (i + 0.5) * step_depth_m, 0, h / 2),
                 (step_depth_m / 2, width_m / 2, h / 2))


def stairs_layout(step_height_m: float = 0.05, step_depth_m: float = 0.3, n_steps: int = 6,
                  start_x_m: float = 1.0) -> dict[str, float]:
    """Where the flight is: x of the first riser, the landing and the end of the way down."""
    landing = start_x_m + n_steps * step_depth_m
    return {"first_riser_x_m": start_x_m, "landing_start_x_m": landing,
            "landing_end_x_m": landing + 2 * step_depth_m,
            "end_x_m": landing + 2 * step_depth_m + n_steps * step_depth_m,
            "top_m": n_steps * step_height_m}


def add_rough(spec: mujoco.MjSpec, rng: np.random.Generator, n: int = 60,
              max_height_m: float = 0.03, extent_m: float = 6.0) -> None:
    """Random low boxes scattered over [-extent, extent]^2, at most max_height_m high."""
    for i in range(n):
        x, y = rng.uniform(-extent_m, extent_m, size=2)
        h = rng.uniform(0.005, max_height_m)
        sx, sy = rng.uniform(0.1, 0.4, size=2)
        _box(spec, f"rough_{i}", (x, y, h / 2), (sx, sy, h / 2))


def terrain_boxes(model: mujoco.MjModel) -> Array:
    """(B, 6) centre and half sizes of the terrain body's boxes (axis-aligned, unrotated)."""
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, TERRAIN_BODY)
    ids = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body
           and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX]
    if not ids:
        return np.zeros((0, 6))
    return np.concatenate([model.geom_pos[ids], model.geom_size[ids]], axis=1)


def terrain_height(boxes: Array, xy: Array) -> Array:
    """Ground height [m] under points xy (..., 2): the highest box top there, else 0."""
    xp = array_namespace(xy)  # the array API (hmimic.sim.xp): boxes on xy's device
    if len(boxes) == 0:
        return xp.zeros_like(xy[..., 0])
    p = xy[..., None, :]
    inside = xp.all(xp.abs(p - boxes[:, :2]) <= boxes[:, 3:5], axis=-1)
    tops = boxes[:, 2] + boxes[:, 5]
    return xp.max(xp.where(inside, tops, 0.0), axis=-1)
