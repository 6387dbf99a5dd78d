import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hmimic.skeleton import rotations as rot


@pytest.mark.parametrize("order", ["ZYX", "ZXY", "XYZ", "YXZ", "YZX", "XZY"])
def test_euler_matches_scipy_intrinsic(order):
    rng = np.random.default_rng(1)
    ang = rng.uniform(-np.pi, np.pi, size=(50, 3))
    ours = rot.euler_to_matrix(ang, order)
    ref = Rotation.from_euler(order, ang).as_matrix()  # uppercase: intrinsic
    np.testing.assert_allclose(ours, ref, atol=1e-12)


def test_quaternion_round_trip_and_scipy_order():
    rng = np.random.default_rng(2)
    r = Rotation.random(200, random_state=3).as_matrix()
    q = rot.matrix_to_quat_wxyz(r)
    np.testing.assert_allclose(rot.quat_wxyz_to_matrix(q), r, atol=1e-12)
    ref = Rotation.from_matrix(r).as_quat()  # scipy is (x, y, z, w)
    ref = np.where(ref[:, 3:] < 0, -ref, ref)
    np.testing.assert_allclose(rot.wxyz_to_xyzw(q), ref, atol=1e-12)
    assert rng is not None


def test_quat_mul_composes_like_matrices():
    a, b = Rotation.random(2, random_state=4).as_matrix()
    qa, qb = rot.matrix_to_quat_wxyz(a), rot.matrix_to_quat_wxyz(b)
    np.testing.assert_allclose(rot.quat_wxyz_to_matrix(rot.quat_mul(qa, qb)), a @ b, atol=1e-12)


def test_slerp_endpoints_midpoint_and_shortest_path():
    q0 = rot.matrix_to_quat_wxyz(np.eye(3))
    q1 = rot.matrix_to_quat_wxyz(rot.axis_rotation("Z", np.array(np.pi / 2)))
    np.testing.assert_allclose(rot.slerp(q0, q1, 0.0), q0, atol=1e-12)
    np.testing.assert_allclose(rot.slerp(q0, q1, 1.0), q1, atol=1e-12)
    mid = rot.quat_wxyz_to_matrix(rot.slerp(q0, q1, 0.5))
    np.testing.assert_allclose(mid, rot.axis_rotation("Z", np.array(np.pi / 4)), atol=1e-12)
    # -q1 is the same rotation: slerp must take the short way and give the same midpoint
    np.testing.assert_allclose(rot.quat_wxyz_to_matrix(rot.slerp(q0, -q1, 0.5)), mid, atol=1e-12)


def test_rotation_between_maps_u_to_v():
    rng = np.random.default_rng(5)
    for _ in range(20):
        u, v = rng.normal(size=3), rng.normal(size=3)
        r = rot.rotation_between(u, v)
        np.testing.assert_allclose(r @ (u / np.linalg.norm(u)), v / np.linalg.norm(v), atol=1e-12)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    r = rot.rotation_between(np.array([1.0, 0, 0]), np.array([-1.0, 0, 0]))
    np.testing.assert_allclose(r @ [1.0, 0, 0], [-1.0, 0, 0], atol=1e-12)


def test_rpy_is_the_urdf_convention():
    rpy = np.array([0.3, -0.4, 1.2])
    ref = Rotation.from_euler("xyz", rpy).as_matrix()  # lowercase: fixed (extrinsic) axes
    np.testing.assert_allclose(rot.rpy_to_matrix(rpy), ref, atol=1e-12)
