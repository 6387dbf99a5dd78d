"""The running reference (issue 39): the kinematic rule on retargeted run clips, checked
against each clip's own speed, and the fit of step frequency and stride against speed
(hmimic.eval.run_fit)."""

from __future__ import annotations

import numpy as np
import pytest

from hmimic.eval.gait import DEFAULT_RULE, alternating_steps
from hmimic.eval.protocols import reference_metrics
from hmimic.eval.run_fit import fit_line, run_reference_fit
from hmimic.stages._robot import resolve_robot

RUNS = ("cmu_09_03_run", "cmu_16_35_run", "cmu_35_18_run", "cmu_35_24_run")


@pytest.fixture(scope="module")
def run_clips(data_dir, urdf, tmp_path_factory):
    from hmimic.retarget.config import RetargetConfig
    from hmimic.stages._sim import clip_arrays
    from hmimic.stages.retarget import run_retarget

    out = tmp_path_factory.mktemp("runs")
    paths = [data_dir / f"mocap/{n}.bvh" for n in RUNS]
    run_retarget(paths, resolve_robot(urdf), out, RetargetConfig(filmstrip=False),
                 keep_flagged=True,
                 stand_seconds=0.0)
    return [clip_arrays(out / f"{n}.parquet", "run") for n in RUNS]


def _rows(clips):
    rows = []
    for c in clips:
        n = c.q.shape[1]
        m = reference_metrics(c, DEFAULT_RULE, [f"j{k}" for k in range(n)], -9 * np.ones(n),
                              9 * np.ones(n))
        rows.append({"clip": c.name, **m})
    return rows


def test_run_clips_cadence_agrees_with_their_speed(run_clips) -> None:
    """Stride x step frequency per foot is the distance covered per second: within 10 % of the
    clip's measured speed on every run clip (the 0.3 m/s speed threshold gave 1.18 m x 1.57 Hz
    = 1.84 m/s on CMU 35_24 at 2.97 m/s), with a flight phase and runner's duty."""
    for r in _rows(run_clips):
        assert r["stride_m"] * r["step_freq_hz"] == pytest.approx(r["command_m_s"], rel=0.10), r
        assert r["gait"] == "run" and 0.15 < r["duty"] < 0.35 and r["flight"] > 0.3, r["clip"]


def test_fit_through_the_run_clips(run_clips) -> None:
    fit = run_reference_fit(_rows(run_clips))
    assert fit["stride_m"]["slope"] > 0 and fit["stride_m"]["n"] == len(RUNS)
    at3 = fit["step_freq_hz"]["intercept"] + 3.0 * fit["step_freq_hz"]["slope"]
    assert 1.1 < at3 < 1.6  # per foot: a cadence of 2.2-3.2 steps/s, a human runner's
    assert fit["stride_m"]["residual_std"] < 0.15


def test_line_fit_by_hand_and_alternating_steps() -> None:
    f = fit_line([1.0, 2.0, 3.0], [2.0, 3.0, 5.0])
    assert (f.slope, f.intercept) == pytest.approx((1.5, 0.333333), abs=1e-5)
    assert f.residual_std == pytest.approx(np.sqrt(1 / 6), abs=1e-9)  # residuals 1/6,-1/3,1/6
    with pytest.raises(ValueError):
        fit_line([1.0], [1.0])
    # left lands at 0.1 s and 0.9 s, right at 0.5 s, 1 m apart: 1.25 Hz per foot, 2 m strides
    t, dt = 100, 0.01
    c = np.zeros((t, 2), dtype=bool)
    c[10:20, 0] = c[90:100, 0] = c[50:60, 1] = True
    pos = np.zeros((t, 2, 3))
    pos[:, 0, 0] = np.where(np.arange(t) >= 90, 2.0, 0.0)
    pos[:, 1, 0] = 1.0
    freq, stride, n = alternating_steps(c, pos, dt)
    assert n == 2 and freq == pytest.approx(1.25) and stride == pytest.approx(2.0)


def test_midstance_knee_by_hand() -> None:
    from hmimic.eval.gait import midstance_knee

    c = np.zeros((20, 2), dtype=bool)
    c[2:7, 0] = True  # interior stance, middle frame 4
    c[10:14, 1] = True  # interior stance, middle frame (10 + 13) // 2 = 11
    c[16:20, 0] = True  # runs to the window's end: not counted
    q = np.zeros((20, 2))
    q[4, 0], q[11, 1], q[18, 0] = 0.2, 0.4, 9.0
    assert midstance_knee(c, q) == pytest.approx(0.3)
    assert np.isnan(midstance_knee(np.zeros((5, 2), dtype=bool), q[:5]))
