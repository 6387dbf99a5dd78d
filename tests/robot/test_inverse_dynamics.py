"""Inverse dynamics with contact forces solved (hmimic.robot.inverse_dynamics), against
physics by hand: a robot held still by both soles carries exactly its weight with no residual;
a robot in free fall needs no wrench at all (so the free flyer's velocity convention is the one
RNEA expects); a wrench beyond the feet (a pull) is left as residual; and the feasibility table
of the real clips says what the issue's speed cap rests on."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hmimic.robot.inverse_dynamics import clip_inverse_dynamics, percentile_ratio

FOOT = np.array([[[-0.10, -0.07], [0.14, 0.07]]] * 2)  # footprint rectangles in the sole frames


def _still(robot, frames: int = 15, base_z: float = 1.0) -> np.ndarray:
    q = pin.neutral(robot.model)
    q[2] = base_z
    q[7:] = robot.stand_q()
    return np.tile(q, (frames, 1))


def _mass(robot) -> float:
    return float(sum(robot.model.inertias[i].mass for i in range(robot.model.njoints)))


def test_standing_still_carries_the_weight(robot) -> None:
    q = _still(robot)
    res = clip_inverse_dynamics(robot.model, q, 0.02, np.ones((len(q), 2), bool),
                                ("L_SOLE", "R_SOLE"), np.zeros(robot.model.nv - 6), FOOT)
    fz = res.wrench[:, :, 2].sum(axis=1)
    np.testing.assert_allclose(fz, _mass(robot) * 9.81, rtol=1e-3)
    assert np.abs(res.residual).max() < 1e-3 * _mass(robot) * 9.81
    assert np.abs(res.qvel_rad_s).max() < 1e-9
    # the torques hold the pose against gravity: the knees carry load, all within the limits
    assert np.all(np.abs(res.tau_nm).max(axis=0) < robot.effort_max)


def test_free_fall_needs_no_wrench(robot) -> None:
    """A tilted, spinning-free robot falling from rest with a horizontal drift: the base rows
    of RNEA vanish only if the accelerations are read in pinocchio's body-frame tangent."""
    dt, t = 0.02, 21
    q = _still(robot, t)
    tilt = pin.Quaternion(pin.rpy.rpyToMatrix(0.3, -0.2, 0.7))
    q[:, 3:7] = tilt.coeffs()
    time = np.arange(t) * dt
    q[:, 0] = 1.5 * time
    q[:, 2] = 2.0 - 0.5 * 9.81 * time ** 2
    res = clip_inverse_dynamics(robot.model, q, dt, np.zeros((t, 2), bool),
                                ("L_SOLE", "R_SOLE"), np.zeros(robot.model.nv - 6), FOOT)
    inner = slice(4, -4)  # the filter's edges extrapolate
    assert np.abs(res.residual[inner]).max() < 1e-6 * _mass(robot) * 9.81
    assert np.abs(res.tau_nm[inner]).max() < 1e-6


def test_a_pull_is_residual_not_a_foot_force(robot) -> None:
    """Accelerating upwards at 2 g from the feet is a push; the same as a free fall in
    reverse (down at 2 g) would need the floor to pull: no foot force, all residual."""
    dt, t = 0.02, 21
    time = np.arange(t) * dt
    for sign in (+1.0, -1.0):
        q = _still(robot, t)
        q[:, 2] = 1.0 + sign * 0.5 * 2.0 * 9.81 * time ** 2
        res = clip_inverse_dynamics(robot.model, q, dt, np.ones((t, 2), bool),
                                    ("L_SOLE", "R_SOLE"), np.zeros(robot.model.nv - 6), FOOT)
        k = t // 2
        fz = res.wrench[k, :, 2].sum()
        want = _mass(robot) * 9.81 * (1.0 + sign * 2.0)
        if sign > 0:
            assert fz == pytest.approx(want, rel=2e-3)
        else:
            assert fz == pytest.approx(0.0, abs=1e-6)
            assert res.residual[k, 2] == pytest.approx(-want, rel=2e-3)  # the floor would pull


def test_percentile_ratio() -> None:
    v = np.array([[1.0, -4.0], [3.0, 2.0], [-2.0, 0.0]])
    np.testing.assert_allclose(percentile_ratio(v, np.array([2.0, 4.0]), 50.0), [1.0, 0.5])


def test_feasibility_of_the_run_clips(retargeted, tmp_path) -> None:
    """The stage on the fixture's walk and crouch walk: the legs' speeds sit far below
    JAXON's 17 rad/s and the torques below its effort limits."""
    from hmimic.stages.feasibility import run_feasibility

    s = run_feasibility(retargeted, tmp_path / "f", labels=("walk", "squat_walk"))
    assert {r["clip"] for r in s["clips"]} >= {"cmu_02_01_walk"}
    assert (tmp_path / "f/feasibility_joints.parquet").is_file()
    import pandas as pd

    j = pd.read_parquet(tmp_path / "f/feasibility_joints.parquet")
    legs = j[j["joint"].str.contains("LEG")]
    assert legs["speed_p95_ratio"].max() < 0.8
    assert legs["torque_p95_ratio"].max() < 1.5
