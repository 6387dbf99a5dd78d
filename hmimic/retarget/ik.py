"""Multi-objective whole-body IK (HumanMimic eq. for C = sum_i kappa_i C_i), built once per robot.

    C1 = sum_k |p_k(theta) - p^_k|^2                      key-joint positions [m^2]
    C2 = sum_e |p_e(theta) - p^_e|^2 + w_rot^2 |e_R|^2     end-effector poses
                                                 with |e_R|^2 = |R_e - R^_e|_F^2 / 2
    C3 = |theta - theta_prev|^2                            minimal displacement [rad^2]

subject to the hard bounds max(q_min, theta_prev - v_max dt) <= theta <= min(q_max, theta_prev +
v_max dt). Targets are expressed in the robot's root (base) frame. The residual r(theta, params)
with cost |r|^2 and its Jacobian are one CasADi Function with the targets, theta_prev and the
weights as parameters, so the problem is built once and reused for every frame.

Two solvers share it: `gn`, a projected Gauss-Newton with an active set on the bounds (numpy
linear algebra on CasADi's residual and Jacobian), and `ipopt` through CasADi's nlpsol.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from hmimic.retarget.casadi_fk import fk_frames_sx
from hmimic.retarget.compiled import compile_functions
from hmimic.robot.kinematics import KinematicTree

Array = NDArray[np.float64]


@dataclass(frozen=True)
class IkWeights:
    """kappa_1..3 as in the paper, plus the orientation weight of the pose goal [m/rad]."""

    key: float = 1.0
    ee: float = 1.0
    displacement: float = 0.2
    rot_m_per_rad: float = 0.1
    root_rot_per_rad: float = 1.0  # regulariser of the root correction (root_dofs = 6)
    root_pos_per_m: float = 10.0


@dataclass
class IkProblem:
    tree: KinematicTree  # frames: key joints (n_k) then end effectors (n_e)
    n_key: int
    n_ee: int
    residual: ca.Function  # (theta, params) -> (r, J)
    normal: Any  # (theta, params) -> (cost |r|^2, gradient J^T r, Gauss-Newton J^T J)
    cost: Any  # (theta, params) -> cost, for the line search
    n_params: int
    jit: bool
    n_root: int = 0  # 6: the root pose is refined (rotation rho, translation tau) in the IK

    @property
    def n_q(self) -> int:
        return len(self.tree.joint_names)

    @property
    def n_x(self) -> int:
        return self.n_q + self.n_root

    def params(self, key_pos: Array, ee_pos: Array, ee_rot: Array, q_prev: Array,
               w: IkWeights, key_weight: Array | None = None,
               ee_weight: Array | None = None) -> Array:
        """Parameter vector; key_weight / ee_weight scale each residual (default 1).
        q_prev holds the previous solution x = [theta, rho, tau] (n_x values)."""
        kw = np.ones(self.n_key) if key_weight is None else key_weight
        ew = np.ones(self.n_ee) if ee_weight is None else ee_weight
        return np.concatenate([key_pos.ravel(), ee_pos.ravel(), ee_rot.reshape(-1), q_prev,
                               np.sqrt([w.key, w.ee, w.displacement]), [w.rot_m_per_rad], kw,
                               ew, [w.root_rot_per_rad, w.root_pos_per_m]])


def _rot_err(r_target: ca.SX, r: ca.SX) -> ca.SX:
    """(R - R^)/sqrt(2), flattened: |.|^2 = 2 (1 - cos angle) ~ angle^2, and unlike the vee of
    the skew part it has no spurious zero at 180 degrees."""
    return ca.vec(r - r_target) / np.sqrt(2.0)


def root_rotation_sx(rho: ca.SX) -> ca.SX:
    """R_z(rho_2) R_y(rho_1) R_x(rho_0): the root correction (smooth at zero)."""
    cx, sx_, cy, sy, cz, sz = (ca.cos(rho[0]), ca.sin(rho[0]), ca.cos(rho[1]), ca.sin(rho[1]),
                               ca.cos(rho[2]), ca.sin(rho[2]))
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, cx, -sx_), ca.horzcat(0, sx_, cx))
    ry = ca.vertcat(ca.horzcat(cy, 0, sy), ca.horzcat(0, 1, 0), ca.horzcat(-sy, 0, cy))
    rz = ca.vertcat(ca.horzcat(cz, -sz, 0), ca.horzcat(sz, cz, 0), ca.horzcat(0, 0, 1))
    return rz @ ry @ rx


def root_rotation(rho: Array) -> Array:
    """numpy twin of root_rotation_sx for (T, 3) corrections; (T, 3, 3)."""
    from hmimic.skeleton.rotations import euler_to_matrix

    return euler_to_matrix(np.asarray(rho)[..., ::-1], "ZYX")


def build_ik(tree: KinematicTree, n_key: int, jit: bool = True,
             root_dofs: int = 0) -> IkProblem:
    """Build the residual function; `tree` frames are the n_key key joints then the EEs.

    jit compiles the normal-equation and cost functions to C (about 2 s the first time, then
    cached) and calls them through ctypes; without a compiler it falls back to CasADi's SX
    virtual machine. root_dofs = 6 adds a bounded, regularised correction of the root pose
    (rotation rho, translation tau, applied as p -> R(rho) p + tau) to the variables."""
    if root_dofs not in (0, 6):
        raise ValueError("root_dofs must be 0 or 6")
    n_q, n_ee = len(tree.joint_names), len(tree.frame_names) - n_key
    x = ca.SX.sym("x", n_q + root_dofs)
    q = x[:n_q]
    key_t = ca.SX.sym("key", 3, n_key)
    ee_p = ca.SX.sym("ee_p", 3, n_ee)
    ee_r = ca.SX.sym("ee_r", 3, 3 * n_ee)  # row-major 3x3 blocks, flattened per EE below
    q_prev = ca.SX.sym("q_prev", n_q + root_dofs)
    sw = ca.SX.sym("sw", 3)
    w_rot = ca.SX.sym("w_rot")
    kw = ca.SX.sym("kw", n_key)
    ew = ca.SX.sym("ew", n_ee)
    w_root = ca.SX.sym("w_root", 2)
    rot, pos = fk_frames_sx(tree, q)
    if root_dofs:
        r_root = root_rotation_sx(x[n_q:n_q + 3])
        rot = [r_root @ r for r in rot]
        pos = [r_root @ p_ + x[n_q + 3:n_q + 6] for p_ in pos]
    res = []
    for k in range(n_key):
        res.append(sw[0] * kw[k] * (pos[k] - key_t[:, k]))
    for e in range(n_ee):
        res.append(sw[1] * ew[e] * (pos[n_key + e] - ee_p[:, e]))
        res.append(sw[1] * ew[e] * w_rot * _rot_err(ee_r[:, 3 * e:3 * e + 3], rot[n_key + e]))
    res.append(sw[2] * (x - q_prev))
    if root_dofs:
        res.append(w_root[0] * x[n_q:n_q + 3])
        res.append(w_root[1] * x[n_q + 3:n_q + 6])
    r = ca.vertcat(*res)
    # parameters in the order of IkProblem.params (ee_r given row-major per EE)
    ee_r_flat = ca.SX.sym("ee_r_flat", 9 * n_ee)
    subs = []
    for e in range(n_ee):
        blk = ca.reshape(ee_r_flat[9 * e:9 * e + 9], 3, 3).T  # row-major -> matrix
        subs.append(blk)
    r = ca.substitute(r, ee_r, ca.horzcat(*subs)) if n_ee else r
    p = ca.vertcat(ca.vec(key_t), ca.vec(ee_p), ee_r_flat, q_prev, sw, w_rot, kw, ew, w_root)
    jac = ca.jacobian(r, x)
    fn = ca.Function("ik_residual", [x, p], [r, jac], ["q", "p"], ["r", "J"])
    normal = ca.Function("ik_normal", [x, p], [ca.sumsqr(r), jac.T @ r, jac.T @ jac],
                         ["q", "p"], ["cost", "g", "H"])
    cost = ca.Function("ik_cost", [x, p], [ca.sumsqr(r)], ["q", "p"], ["cost"])
    compiled = compile_functions([normal, cost], "hmimic_ik") if jit else None
    n_p = int(p.shape[0])
    if compiled is not None:
        return IkProblem(tree, n_key, n_ee, fn, compiled[0], compiled[1], n_p, True, root_dofs)
    return IkProblem(tree, n_key, n_ee, fn, normal, cost, n_p, False, root_dofs)


@dataclass(frozen=True)
class SolveStats:
    iterations: int
    cost: float
    success: bool


def _scalar(x: Any) -> float:
    """First element of a CasADi DM, a numpy array or a list of them, as a float."""
    if isinstance(x, list):
        x = x[0]
    return float(np.asarray(x).ravel()[0])


def _projected(g: Array, q: Array, lb: Array, ub: Array) -> tuple[Array, NDArray[np.bool_]]:
    """Gradient with the components that push against an active bound removed; free mask."""
    free = ~(((q <= lb + 1e-12) & (g > 0)) | ((q >= ub - 1e-12) & (g < 0)))
    return np.where(free, g, 0.0), free


def solve_gn(prob: IkProblem, q0: Array, params: Array, lb: Array, ub: Array,
             max_iter: int = 6, rel_tol: float = 1e-4, grad_tol: float = 1e-6,
             damping: float = 1e-6) -> tuple[Array, SolveStats]:
    """Projected Gauss-Newton (Levenberg-Marquardt damped) with an active set on the bounds and
    an Armijo backtracking line search along the projected path; the result is in [lb, ub].

    Success: the projected gradient is below grad_tol, or the cost stopped decreasing (relative
    change below rel_tol) within max_iter iterations."""
    q = np.clip(q0, lb, ub)
    out = prob.normal(q, params)
    cost = _scalar(out[0])
    for it in range(1, max_iter + 1):
        g, h = np.asarray(out[1]).ravel(), np.asarray(out[2])
        pg, free = _projected(g, q, lb, ub)
        if np.max(np.abs(pg)) < grad_tol:
            return q, SolveStats(it - 1, cost, True)
        hf = h[np.ix_(free, free)]
        hf = hf + damping * (np.diag(np.diag(hf)) + np.eye(len(hf)))
        step = np.zeros_like(q)
        step[free] = -np.linalg.solve(hf, g[free])
        alpha, q_new, c_new = 1.0, q, cost
        while alpha > 1e-3:
            q_new = np.clip(q + alpha * step, lb, ub)
            c_new = _scalar(prob.cost(q_new, params))
            if c_new <= cost + 1e-4 * float(g @ (q_new - q)):
                break
            alpha *= 0.5
        if c_new > cost:  # no decrease along the projected path: stationary for this model
            return q, SolveStats(it, cost, True)
        q, decrease = q_new, cost - c_new
        out = prob.normal(q, params)
        cost = _scalar(out[0])
        if decrease <= rel_tol * max(cost, 1e-12):
            return q, SolveStats(it, cost, True)
    pg, _ = _projected(np.asarray(out[1]).ravel(), q, lb, ub)
    return q, SolveStats(max_iter, cost, bool(np.max(np.abs(pg)) < grad_tol))


class IpoptSolver:
    """The same problem through CasADi's IPOPT; built once, reused for every frame."""

    def __init__(self, prob: IkProblem, max_iter: int = 50):
        q = ca.SX.sym("q", prob.n_x)
        p = ca.SX.sym("p", prob.n_params)
        r, _ = prob.residual(q, p)
        opts: dict[str, Any] = {"ipopt.print_level": 0, "print_time": False,
                                "ipopt.max_iter": max_iter,
                "ipopt.tol": 1e-10, "ipopt.hessian_approximation": "exact",
                "ipopt.warm_start_init_point": "yes"}
        self.solver = ca.nlpsol("ik_ipopt", "ipopt", {"x": q, "p": p, "f": ca.sumsqr(r)}, opts)

    def __call__(self, q0: Array, params: Array, lb: Array, ub: Array) -> tuple[Array, SolveStats]:
        sol = self.solver(x0=np.clip(q0, lb, ub), p=params, lbx=lb, ubx=ub)
        st = self.solver.stats()
        q = np.clip(np.asarray(sol["x"]).ravel(), lb, ub)
        return q, SolveStats(int(st.get("iter_count", 0)), float(sol["f"]), bool(st["success"]))
