"""Multi-objective whole-body IK (HumanMimic eq. for C = sum_i kappa_i C_i), built once per robot.

    C1 = sum_k |p_k(theta) - p^_k|^2                      key-joint positions [m^2]
    C2 = sum_e |p_e(theta) - p^_e|^2 + w_rot^2 |e_R|^2     end-effector poses
                                                 with e_R = vee(R^_e^T R_e - R_e^T R^_e) / 2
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
from hmimic.robot.kinematics import KinematicTree

Array = NDArray[np.float64]


@dataclass(frozen=True)
class IkWeights:
    """kappa_1..3 as in the paper, plus the orientation weight of the pose goal [m/rad]."""

    key: float = 1.0
    ee: float = 1.0
    displacement: float = 0.2
    rot_m_per_rad: float = 0.1


@dataclass
class IkProblem:
    tree: KinematicTree  # frames: key joints (n_k) then end effectors (n_e)
    n_key: int
    n_ee: int
    residual: ca.Function  # (theta, params) -> (r, J)
    normal: ca.Function  # (theta, params) -> (cost |r|^2, gradient J^T r, Gauss-Newton J^T J)
    n_params: int
    jit: bool

    @property
    def n_q(self) -> int:
        return len(self.tree.joint_names)

    def params(self, key_pos: Array, ee_pos: Array, ee_rot: Array, q_prev: Array,
               w: IkWeights, key_weight: Array | None = None) -> Array:
        kw = np.ones(self.n_key) if key_weight is None else key_weight
        return np.concatenate([key_pos.ravel(), ee_pos.ravel(), ee_rot.reshape(-1), q_prev,
                               np.sqrt([w.key, w.ee, w.displacement]), [w.rot_m_per_rad], kw])


def _vee_err(r_target: ca.SX, r: ca.SX) -> ca.SX:
    m = r_target.T @ r - r.T @ r_target
    return 0.5 * ca.vertcat(m[2, 1], m[0, 2], m[1, 0])


def build_ik(tree: KinematicTree, n_key: int, jit: bool = True) -> IkProblem:
    """Build the residual function; `tree` frames are the n_key key joints then the EEs.

    jit compiles the normal-equation function with the system C compiler (about 2 s, once);
    without a compiler it falls back to CasADi's SX virtual machine."""
    n_q, n_ee = len(tree.joint_names), len(tree.frame_names) - n_key
    q = ca.SX.sym("q", n_q)
    key_t = ca.SX.sym("key", 3, n_key)
    ee_p = ca.SX.sym("ee_p", 3, n_ee)
    ee_r = ca.SX.sym("ee_r", 3, 3 * n_ee)  # row-major 3x3 blocks, flattened per EE below
    q_prev = ca.SX.sym("q_prev", n_q)
    sw = ca.SX.sym("sw", 3)
    w_rot = ca.SX.sym("w_rot")
    kw = ca.SX.sym("kw", n_key)
    rot, pos = fk_frames_sx(tree, q)
    res = []
    for k in range(n_key):
        res.append(sw[0] * kw[k] * (pos[k] - key_t[:, k]))
    for e in range(n_ee):
        res.append(sw[1] * (pos[n_key + e] - ee_p[:, e]))
        res.append(sw[1] * w_rot * _vee_err(ee_r[:, 3 * e:3 * e + 3], rot[n_key + e]))
    res.append(sw[2] * (q - q_prev))
    r = ca.vertcat(*res)
    # parameters in the order of IkProblem.params (ee_r given row-major per EE)
    ee_r_flat = ca.SX.sym("ee_r_flat", 9 * n_ee)
    subs = []
    for e in range(n_ee):
        blk = ca.reshape(ee_r_flat[9 * e:9 * e + 9], 3, 3).T  # row-major -> matrix
        subs.append(blk)
    r = ca.substitute(r, ee_r, ca.horzcat(*subs)) if n_ee else r
    p = ca.vertcat(ca.vec(key_t), ca.vec(ee_p), ee_r_flat, q_prev, sw, w_rot, kw)
    jac = ca.jacobian(r, q)
    fn = ca.Function("ik_residual", [q, p], [r, jac], ["q", "p"], ["r", "J"])
    outs = [ca.sumsqr(r), jac.T @ r, jac.T @ jac]
    normal, used_jit = _normal_function(q, p, outs, jit)
    return IkProblem(tree, n_key, n_ee, fn, normal, int(p.shape[0]), used_jit)


def _normal_function(q: ca.SX, p: ca.SX, outs: list[ca.SX], jit: bool) -> tuple[ca.Function, bool]:
    names = (["q", "p"], ["cost", "g", "H"])
    if jit:
        opts: dict[str, Any] = {"jit": True, "compiler": "shell", "jit_cleanup": True,
                "jit_options": {"flags": ["-O2"], "verbose": False}}
        try:
            return ca.Function("ik_normal", [q, p], outs, *names, opts), True
        except RuntimeError:
            pass
    return ca.Function("ik_normal", [q, p], outs, *names), False


@dataclass(frozen=True)
class SolveStats:
    iterations: int
    cost: float
    success: bool


def _projected(g: Array, q: Array, lb: Array, ub: Array) -> tuple[Array, NDArray[np.bool_]]:
    """Gradient with the components that push against an active bound removed; free mask."""
    free = ~(((q <= lb + 1e-12) & (g > 0)) | ((q >= ub - 1e-12) & (g < 0)))
    return np.where(free, g, 0.0), free


def solve_gn(prob: IkProblem, q0: Array, params: Array, lb: Array, ub: Array,
             max_iter: int = 4, step_tol: float = 1e-7, grad_tol: float = 1e-6,
             damping: float = 1e-9) -> tuple[Array, SolveStats]:
    """Projected Gauss-Newton with an active set on the bounds; the result is inside [lb, ub].

    Success: the projected gradient of the cost is below grad_tol at the returned point."""
    q = np.clip(q0, lb, ub)
    it = 0
    for it in range(1, max_iter + 1):
        out = prob.normal(q, params)
        cost, g, h = float(out[0]), np.asarray(out[1]).ravel(), np.asarray(out[2])
        pg, free = _projected(g, q, lb, ub)
        if np.max(np.abs(pg)) < grad_tol:
            return q, SolveStats(it - 1, float(cost), True)
        hf = h[np.ix_(free, free)] + damping * np.eye(int(free.sum()))
        step = np.zeros_like(q)
        step[free] = -np.linalg.solve(hf, g[free])
        q_new = np.clip(q + step, lb, ub)
        small = np.max(np.abs(q_new - q)) < step_tol
        q = q_new
        if small:
            break
    out = prob.normal(q, params)
    cost = float(out[0])
    pg, _ = _projected(np.asarray(out[1]).ravel(), q, lb, ub)
    return q, SolveStats(it, float(cost), bool(np.max(np.abs(pg)) < grad_tol))


class IpoptSolver:
    """The same problem through CasADi's IPOPT; built once, reused for every frame."""

    def __init__(self, prob: IkProblem, max_iter: int = 50):
        q = ca.SX.sym("q", prob.n_q)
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
