"""The support polygon and capture point of the env's capture term (hmimic.sim.support), by hand
and against scipy's convex hull with a plain loop over its edges."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from hmimic.sim.support import (
    GRAVITY_M_S2,
    capture_point_xy,
    excursion_m,
    footprint_world,
    hull_distance,
)

SQUARE = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


def _edge_loop_distance(p, pts):
    """Reference: 0 inside scipy's hull, else the least distance to one of its edges."""
    hull = ConvexHull(pts)
    if np.all(hull.equations[:, :2] @ p + hull.equations[:, 2] <= 1e-12):
        return 0.0
    best = np.inf
    for a, b in hull.simplices:
        ab, ap = pts[b] - pts[a], p - pts[a]
        t = np.clip(ap @ ab / (ab @ ab), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(ap - t * ab)))
    return best


def test_hull_distance_by_hand():
    pts = np.tile(SQUARE, (5, 1, 1))
    p = np.array([[0.3, -0.2], [2.0, 0.0], [2.0, 2.0], [1.0, 0.5], [-1.0, -4.0]])
    d = hull_distance(p, pts, np.ones((5, 4), bool))
    np.testing.assert_allclose(d, [0.0, 1.0, np.sqrt(2.0), 0.0, 3.0], atol=1e-12)


def test_hull_distance_uses_only_the_valid_points():
    pts = np.tile(SQUARE, (3, 1, 1))
    valid = np.array([[True, True, False, False],  # the bottom edge only: a segment
                      [False, False, True, False],  # one point
                      [False, False, False, False]])
    p = np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    np.testing.assert_allclose(hull_distance(p, pts, valid), [1.0, 1.0, np.inf])


def test_hull_distance_matches_scipy_on_random_polygons():
    rng = np.random.default_rng(3)
    n, k = 300, 8
    pts = rng.normal(size=(n, k, 2)) * rng.uniform(0.05, 0.2, size=(n, 1, 2))
    p = rng.normal(size=(n, 2)) * 0.1
    got = hull_distance(p, pts, np.ones((n, k), bool))
    want = [_edge_loop_distance(p[i], pts[i]) for i in range(n)]
    np.testing.assert_allclose(got, want, atol=1e-12)
    assert 0.2 < np.mean(np.asarray(want) == 0.0) < 0.8  # both sides of the hull were tested


def test_capture_point_is_the_lip_one():
    h = GRAVITY_M_S2 / 4.0  # w0 = 2 /s
    com = np.array([[0.1, -0.2, h], [0.0, 0.0, h]])
    vel = np.array([[1.0, 0.5, -3.0], [0.0, 0.0, 0.0]])
    xi = capture_point_xy(com, vel, np.array([h, h]))
    np.testing.assert_allclose(xi, [[0.6, 0.05], [0.0, 0.0]])


def test_footprint_turns_with_the_sole_heading():
    rect = np.tile(np.array([[-0.1, -0.05], [0.2, -0.05], [0.2, 0.05], [-0.1, 0.05]]), (2, 1, 1))
    sole_xy = np.array([[[1.0, 2.0], [0.0, 0.0]]])
    axes = np.array([[[0.0, 3.0, 0.1], [1.0, 0.0, 0.0]]])  # left turned +90 deg (unnormalised)
    c = footprint_world(sole_xy, axes, rect)
    assert c.shape == (1, 8, 2)
    np.testing.assert_allclose(c[0, 1], [1.0 + 0.05, 2.0 + 0.2], atol=1e-12)  # (0.2, -0.05)
    np.testing.assert_allclose(c[0, 4:], rect[1], atol=1e-12)


@pytest.mark.parametrize("contact, want", [((True, False), 0.9), ((False, True), 0.0),
                                           ((True, True), 0.0), ((False, False), 0.0)])
def test_excursion_counts_the_soles_in_contact(contact, want):
    """Left sole around y = +0.5, right around y = -0.5, capture point under the right one:
    outside the left sole alone by 0.9 m; a flight phase scores both soles."""
    foot = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    corners = np.concatenate([foot + [0.0, 0.5], foot - [0.0, 0.5]])[None]
    d = excursion_m(np.array([[0.0, -0.5]]), corners, np.array([contact]))
    np.testing.assert_allclose(d, [want], atol=1e-12)
