"""CasADi FK and IK: against pinocchio, finite differences, fixed points and hard bounds."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from hmimic.retarget.casadi_fk import fk_function
from hmimic.retarget.ik import IkWeights, IpoptSolver, build_ik, solve_gn
from hmimic.robot.kinematics import fk_frames, tree_from_robot

KEYS = ["LLEG_JOINT2", "LLEG_JOINT3", "LLEG_JOINT4", "L_TOE", "RLEG_JOINT2", "RLEG_JOINT3",
        "RLEG_JOINT4", "R_TOE", "CHEST_JOINT2", "HEAD_JOINT0", "HEAD_JOINT1", "LARM_JOINT2",
        "LARM_JOINT4", "LARM_JOINT7", "RARM_JOINT2", "RARM_JOINT4", "RARM_JOINT7"]
EES = ["LARM_LINK7", "RARM_LINK7", "L_SOLE", "R_SOLE", "HEAD_LINK1"]
DT = 0.02


@pytest.fixture(scope="module")
def prob(robot):
    return build_ik(tree_from_robot(robot, KEYS + EES), len(KEYS), jit=False)


def _bent_pose(robot):
    q = robot.nominal_q.copy()
    j = robot.actuated_joints
    for name, v in [("LARM_JOINT4", -1.0), ("RARM_JOINT4", -1.0), ("LLEG_JOINT3", 0.8),
                    ("RLEG_JOINT3", 0.8), ("LLEG_JOINT2", -0.4), ("RLEG_JOINT2", -0.4),
                    ("LARM_JOINT2", 0.5), ("RARM_JOINT2", -0.5), ("LLEG_JOINT4", -0.4),
                    ("RLEG_JOINT4", -0.4), ("CHEST_JOINT1", 0.3)]:
        q[j.index(name)] = v
    return q


def test_casadi_fk_matches_pinocchio(robot):
    tree = tree_from_robot(robot)
    fk = fk_function(tree)
    for q in np.random.default_rng(0).uniform(robot.q_lower, robot.q_upper, size=(5, 31)):
        pos, rot = fk(q)
        pos, rot = np.asarray(pos).T, np.asarray(rot).reshape(3, -1, 3).transpose(1, 0, 2)
        r_ref, p_ref = robot.frame_poses(q, list(tree.frame_names))
        np.testing.assert_allclose(pos, p_ref, atol=1e-9)
        np.testing.assert_allclose(rot, r_ref, atol=1e-9)


def test_residual_jacobian_matches_finite_differences(robot, prob):
    rng = np.random.default_rng(1)
    q = rng.uniform(robot.q_lower, robot.q_upper) * 0.5
    p = rng.normal(size=prob.n_params)
    r0, jac = (np.asarray(x) for x in prob.residual(q, p))
    h = 1e-6
    fd = np.empty_like(jac)
    for i in range(len(q)):
        dq = np.zeros_like(q)
        dq[i] = h
        fd[:, i] = (np.asarray(prob.residual(q + dq, p)[0]) -
                    np.asarray(prob.residual(q - dq, p)[0])).ravel() / (2 * h)
    np.testing.assert_allclose(jac, fd, atol=1e-7)
    cost, g, hess = prob.normal(q, p)
    np.testing.assert_allclose(float(cost), float(r0.ravel() @ r0.ravel()), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(g).ravel(), jac.T @ r0.ravel(), atol=1e-10)
    assert isinstance(prob.residual, ca.Function)
    assert hess.shape == (31, 31)


def _targets(prob, q):
    rot, pos = fk_frames(prob.tree, q)
    return pos[:, :prob.n_key], pos[:, prob.n_key:], rot[:, prob.n_key:]


def test_static_fixed_point_from_a_perturbed_start(robot, prob):
    q_true = _bent_pose(robot)
    kp, ep, er = _targets(prob, q_true[None])
    q = np.clip(q_true + np.random.default_rng(2).normal(0, 0.05, 31), robot.q_lower,
                robot.q_upper)
    w = IkWeights(100, 100, 0.2, 1.0)
    for _ in range(60):  # frames of a standing clip: the displacement anchor follows q
        q, st = solve_gn(prob, q, prob.params(kp[0], ep[0], er[0], q, w), robot.q_lower,
                         robot.q_upper, max_iter=4)
    assert np.max(np.abs(q - q_true)) < 1e-4
    _, pos = fk_frames(prob.tree, q)
    assert np.max(np.linalg.norm(pos[0, :prob.n_key] - kp[0], axis=1)) < 1e-3


def test_moving_fixed_point(robot, prob):
    """A feasible trajectory's own FK: positions within 1 mm with the default weights; with no
    displacement term the joints come back within 1e-4 rad (the term makes them lag)."""
    t = np.linspace(0, 2 * np.pi, 100)
    amp = np.random.default_rng(3).uniform(-0.15, 0.15, 31)
    qs = np.clip(_bent_pose(robot) + np.sin(t)[:, None] * amp, robot.q_lower, robot.q_upper)
    kp, ep, er = _targets(prob, qs)
    for w, tol_q in ((IkWeights(100, 100, 0.2, 1.0), None), (IkWeights(100, 100, 0.0, 1.0), 1e-4)):
        q, err_q, err_p = qs[0].copy(), [], []
        for i in range(len(qs)):
            lb = np.maximum(robot.q_lower, q - robot.v_max * DT)
            ub = np.minimum(robot.q_upper, q + robot.v_max * DT)
            q, _ = solve_gn(prob, q, prob.params(kp[i], ep[i], er[i], q, w), lb, ub, max_iter=6)
            _, pos = fk_frames(prob.tree, q)
            err_q.append(np.max(np.abs(q - qs[i])))
            err_p.append(np.max(np.linalg.norm(pos[0, :prob.n_key] - kp[i], axis=1)))
        assert max(err_p) < 1e-3
        if tol_q is not None:
            assert max(err_q) < tol_q


def test_unreachable_targets_keep_the_bounds(robot, prob):
    q0 = robot.nominal_q.copy()
    kp, ep, er = _targets(prob, q0[None])
    kp = kp[0] * 3.0  # far outside the workspace
    w = IkWeights(100, 100, 0.2, 1.0)
    lb = np.maximum(robot.q_lower, q0 - robot.v_max * DT)
    ub = np.minimum(robot.q_upper, q0 + robot.v_max * DT)
    q, _ = solve_gn(prob, q0, prob.params(kp, ep[0], er[0], q0, w), lb, ub)
    assert np.all(q >= lb) and np.all(q <= ub)
    assert np.sum((q <= lb + 1e-12) | (q >= ub - 1e-12)) > 0  # some bound is active
    qi, st = IpoptSolver(prob)(q0, prob.params(kp, ep[0], er[0], q0, w), lb, ub)
    assert np.all(qi >= lb) and np.all(qi <= ub)
