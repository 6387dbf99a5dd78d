"""Exact W-1 against closed forms and an independent 1-d implementation."""

import numpy as np
import pytest
from scipy.stats import wasserstein_distance

from hmimic.eval.wasserstein import split_halves, style_groups, w1_exact, w1_floor, w1_report


def test_shifted_cloud_is_the_shift():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(300, 3))
    d = np.array([0.3, -0.4, 1.2])  # |d| = 1.3
    assert w1_exact(a, a + d) == pytest.approx(1.3, rel=1e-9)


def test_two_gaussians_shifted_by_d():
    rng = np.random.default_rng(1)
    a, b = rng.normal(0.0, 1.0, 1000), rng.normal(0.7, 1.0, 1000)
    got = w1_exact(a[:, None], b[:, None])
    assert got == pytest.approx(wasserstein_distance(a, b), rel=1e-6)  # scipy's 1-d formula
    assert got == pytest.approx(0.7, abs=0.1)


def test_report_groups_and_floor():
    rng = np.random.default_rng(2)
    groups = style_groups(2)
    assert groups["feet"] == slice(14, 20)
    ref = rng.normal(size=(800, 20))
    far = ref + np.r_[5.0, np.zeros(19)]  # only the height column moves, by 5 reference stds
    rep = w1_report(far, ref, groups, n=400, repeats=2)
    assert rep["height"]["mean"] == pytest.approx(5.0, rel=0.05)
    assert rep["joint_vel"]["mean"] < 0.3  # subsampling noise only
    floor = w1_floor([ref[:400], ref[400:]], groups, n=400, repeats=2)
    assert floor["height"]["mean"] < 0.3
    a, b = split_halves([np.arange(10)[:, None], np.arange(4)[:, None]])
    assert a.ravel().tolist() == [0, 1, 2, 3, 4, 0, 1] and len(b) == 7
