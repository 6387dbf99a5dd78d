"""Pure functions of the environment: spaces, rewards, PD torque."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hmimic.sim import rewards as R
from hmimic.sim.obs_terms import policy_observation, policy_spec, style_features, style_spec
from hmimic.sim.spaces import (
    projected_gravity,
    quat_rotate,
    quat_rotate_inverse,
    stack_transitions,
)
from hmimic.sim.terminations import fallen
from hmimic.skeleton.rotations import xyzw_to_wxyz


def test_projected_gravity_under_known_tilts():
    upright = np.array([[1.0, 0, 0, 0]])
    np.testing.assert_allclose(projected_gravity(upright), [[0, 0, -1]], atol=1e-12)
    pitch = xyzw_to_wxyz(Rotation.from_euler("y", 90, degrees=True).as_quat())[None]
    np.testing.assert_allclose(projected_gravity(pitch), [[1, 0, 0]], atol=1e-12)  # nose down
    roll = xyzw_to_wxyz(Rotation.from_euler("x", 30, degrees=True).as_quat())[None]
    np.testing.assert_allclose(projected_gravity(roll),
                               [[0, -np.sin(np.pi / 6), -np.cos(np.pi / 6)]], atol=1e-12)


def test_quat_rotate_inverse_matches_scipy():
    rng = np.random.default_rng(0)
    rot = Rotation.random(20, random_state=1)
    v = rng.normal(size=(20, 3))
    got = quat_rotate_inverse(xyzw_to_wxyz(rot.as_quat()), v)
    np.testing.assert_allclose(got, rot.inv().apply(v), atol=1e-12)


def test_space_dimensions_and_order():
    n = 4
    obs = policy_observation(np.ones((n, 3)), 2 * np.ones((n, 3)), 3 * np.ones((n, 3)),
                             4 * np.ones((n, 31)), 5 * np.ones((n, 31)), 6 * np.ones((n, 31)))
    assert obs.shape == (n, 102) == (n, policy_spec(31).size)
    assert obs[0, 0] == 1 and obs[0, 3] == 2 and obs[0, 6] == 3 and obs[0, 9] == 4
    assert obs[0, 40] == 5 and obs[0, 71] == 6
    st = style_features(np.full(n, 0.9), np.ones((n, 3)), np.ones((n, 3)), np.ones((n, 3)),
                        np.ones((n, 31)), np.ones((n, 31)), np.ones((n, 2, 3)))
    assert st.shape == (n, 78) == (n, style_spec(31).size) and st[0, 0] == 0.9
    seq = np.arange(10 * 78, dtype=float).reshape(10, 78)
    stacked = stack_transitions(seq, 2)
    assert stacked.shape == (8, 78 * 3)
    np.testing.assert_array_equal(stacked[3], np.concatenate([seq[3], seq[4], seq[5]]))


def test_velocity_tracking_is_the_papers_formula():
    cmd = np.array([[1.0, 0.0], [2.0, 0.5]])
    vel = np.array([[0.8, 0.1], [2.0, 0.5]])
    yaw_c, yaw = np.array([0.5, -1.0]), np.array([0.2, -1.0])
    lin, ang = R.velocity_tracking(cmd, vel, yaw_c, yaw, 1.5, 0.5, 0.25, 0.3)
    # hand-computed: |v* - v|^2 = 0.05, |v*| = 1 -> 1.5 exp(-0.05 / 0.25) = 1.2281
    assert lin[0] == pytest.approx(1.5 * np.exp(-0.05 / 0.25))
    assert lin[1] == pytest.approx(1.5)  # perfect tracking
    assert ang[0] == pytest.approx(0.5 * np.exp(-0.09 / (0.3 * 0.5)))
    zero_lin, _ = R.velocity_tracking(np.zeros((1, 2)), np.array([[0.1, 0]]), np.zeros(1),
                                      np.zeros(1), 1.0, 1.0, 0.25, 0.25, min_command=0.1)
    assert zero_lin[0] == pytest.approx(np.exp(-0.01 / 0.025))  # floored |v*|


def test_regularisers_and_pd_torque():
    a, a1, a2 = np.array([[1.0, 2.0]]), np.array([[0.5, 2.0]]), np.array([[0.0, 1.0]])
    assert R.action_rate(a, a1)[0] == pytest.approx(0.25)
    assert R.action_jerk(a, a1, a2)[0] == pytest.approx(0.0**2 + (2 - 4 + 1) ** 2)
    assert R.joint_acceleration(np.array([[1.0]]), np.array([[0.0]]), 0.02)[0] == 2500.0
    tau = R.pd_torque(np.array([[0.1, -0.1, 1.0]]), np.zeros((1, 3)), np.array([[0, 0, 2.0]]),
                      np.array([100.0, 100, 100]), np.array([10.0, 10, 10]),
                      np.array([50.0, 50, 50]))
    np.testing.assert_allclose(tau, [[10.0, -10.0, 50.0]])  # signs, and clipped at 50
    assert R.torque(tau)[0] == pytest.approx(100 + 100 + 2500)
    fell = fallen(np.array([0.9, 0.3, 0.9]), 0.5, np.array([0, 0, 2]))
    np.testing.assert_array_equal(fell, [False, True, True])


def test_fast_rotations_match_the_general_formulas():
    """projected_gravity is written out for speed; quat_rotate(_inverse) use a hand-written
    cross product: both against rotation matrices of random unit quaternions."""
    rng = np.random.default_rng(3)
    q = rng.normal(size=(50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    v = rng.normal(size=(50, 3))
    R = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()  # scipy is xyzw
    np.testing.assert_allclose(projected_gravity(q), R.transpose(0, 2, 1) @ [0, 0, -1.0],
                               atol=1e-12)
    np.testing.assert_allclose(quat_rotate(q, v), np.einsum("nij,nj->ni", R, v), atol=1e-12)
    np.testing.assert_allclose(quat_rotate_inverse(q, v), np.einsum("nji,nj->ni", R, v),
                               atol=1e-12)


def test_feet_air_time_pays_air_time_minus_target_at_touchdowns_under_moving_commands():
    air = np.array([[0.6, 0.1], [0.6, 0.1], [0.3, 0.2]])
    touchdown = np.array([[True, True], [True, False], [True, False]])
    moving = np.array([True, True, False])
    np.testing.assert_allclose(R.feet_air_time(air, touchdown, 0.4, moving),
                               [(0.6 - 0.4) + (0.1 - 0.4), 0.6 - 0.4, 0.0])


def test_feet_slip_sums_the_horizontal_speed_of_the_soles_in_contact():
    vel = np.array([[[0.03, 0.04], [1.0, 0.0]], [[0.0, 0.2], [0.6, 0.8]]])  # (N, feet, xy)
    contact = np.array([[True, False], [True, True]])
    np.testing.assert_allclose(R.feet_slip(vel, contact), [0.05, 0.2 + 1.0])


def test_low_pass_is_a_first_order_filter():
    x = np.ones(3)
    np.testing.assert_array_equal(R.low_pass(np.zeros(3), x, 0.02, 0.0), x)  # off: x itself
    f = np.zeros(3)
    for _ in range(50):  # a unit step held for one time constant (1 s at 50 Hz)
        f = R.low_pass(f, x, 0.02, 1.0)
    np.testing.assert_allclose(f, 1.0 - np.exp(-1.0), rtol=1e-12)
