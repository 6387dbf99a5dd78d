"""How hard a push a robot can take standing without a step: the linear inverted pendulum's
capture point xi = c + v / w0 (w0 = sqrt(g / height of the centre of mass)) must stay inside
the support polygon of both soles, so a base velocity change v along direction u is
recoverable by ankle torque alone only while |v| <= w0 * (distance from the CoM's ground point
to the polygon edge along u). A hip strategy (spinning the trunk) stretches the bound a little;
past it the robot must step. Pure functions of arrays; the model side is
hmimic.sim.model.stand_support."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull

from hmimic.sim.support import GRAVITY_M_S2  # one constant for the env's term and this

Array = NDArray[np.float64]


def edge_distance(point_xy: Array, polygon_xy: Array, directions_rad: Array) -> Array:
    """Distance [m] from a point inside the convex hull of `polygon_xy` (K, 2) to the hull's
    boundary along each direction (world angle, rad)."""
    eq = ConvexHull(polygon_xy).equations  # a . x + b <= 0 inside
    u = np.stack([np.cos(directions_rad), np.sin(directions_rad)], axis=-1)  # (D, 2)
    slack = -(eq[:, :2] @ point_xy + eq[:, 2])  # (F,) >= 0 inside
    if (slack < 0).any():
        raise ValueError("the point is outside the support polygon")
    rate = u @ eq[:, :2].T  # (D, F): how fast each face's constraint is used up along u
    t = np.where(rate > 1e-12, slack / np.where(rate > 1e-12, rate, 1.0), np.inf)
    return t.min(axis=1)


def no_step_push_bound(com_xyz: Array, footprint_xy: Array, directions_rad: Array,
                       floor_z_m: float = 0.0) -> Array:
    """The largest base velocity change [m/s] along each direction whose capture point stays
    in the support polygon (the LIP bound for recovering without a step)."""
    w0 = np.sqrt(GRAVITY_M_S2 / (com_xyz[2] - floor_z_m))
    return w0 * edge_distance(com_xyz[:2], footprint_xy, directions_rad)


def fraction_within(com_xyz: Array, footprint_xy: Array, max_per_axis_m_s: float,
                    floor_z_m: float = 0.0, grid: int = 401) -> float:
    """The share of pushes drawn uniformly in [-v, v] per horizontal axis (the env's random
    pushes) that stay within the no-step bound, counted on a `grid` x `grid` lattice over the
    square."""
    g = np.linspace(-max_per_axis_m_s, max_per_axis_m_s, grid)
    vx, vy = (a.ravel() for a in np.meshgrid(g, g))
    bound = no_step_push_bound(com_xyz, footprint_xy, np.arctan2(vy, vx), floor_z_m)
    return float((np.hypot(vx, vy) <= bound).mean())


def falls_by_bound(share_of_bound: Array, fell_after: NDArray[np.bool_],
                   edges: tuple[float, ...] = (0.0, 0.5, 0.75, 1.0, 1.25, np.inf),
                   stepped_after: NDArray[np.bool_] | None = None) -> dict[str, Any]:
    """Kicks by their size as a share of the no-step bound along their direction (1: at the
    bound), each with whether a fall came before the next kick: the kicks, falls and fall
    rate within the bound (share <= 1) and beyond it, and per bin of `edges` (an open last
    edge: share_to None). A robot that balances to the bound but never steps falls only
    beyond it; `fall_rate` is None where a group has no kicks. With `stepped_after` (a step
    before the next kick or fall, per kick) each group also counts the kicks answered by a
    step and the falls among those: a robot that recovers by stepping steps beyond the bound
    and falls less where it does."""
    share = np.asarray(share_of_bound, dtype=float)
    fell = np.asarray(fell_after, dtype=bool)
    stepped = None if stepped_after is None else np.asarray(stepped_after, dtype=bool)

    def group(sel: NDArray[np.bool_]) -> dict[str, Any]:
        n, k = int(sel.sum()), int((sel & fell).sum())
        out: dict[str, Any] = {"pushes": n, "falls": k, "fall_rate": k / n if n else None}
        if stepped is not None:
            out |= {"stepped": int((sel & stepped).sum()),
                    "stepped_falls": int((sel & stepped & fell).sum())}
        return out
    bins = [{"share_from": float(lo), "share_to": float(hi) if np.isfinite(hi) else None}
            | group((share > lo) & (share <= hi))
            for lo, hi in zip(edges[:-1], edges[1:], strict=True)]
    return {"within": group(share <= 1.0), "beyond": group(share > 1.0), "bins": bins}
