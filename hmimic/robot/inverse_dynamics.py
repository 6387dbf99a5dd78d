"""What a motion asks of the motors: inverse dynamics of a floating-base trajectory with the
contact forces solved so that the base needs no external wrench (issue 39, "can JAXON run?").

Per frame: pinocchio's RNEA gives the generalised forces of the whole robot, tau_full = M(q) a
+ h(q, v) (+ armature x joint accelerations, the rotors' reflected inertia). The six base rows
must come from the soles in contact: sum_c J_c,base^T w_c = tau_full[:6], with w_c the 6-d
wrench at sole c (world-aligned, at the sole point). Each sole's wrench is made of forces at
the four corners of its footprint, each a non-negative mix of the edges of a friction pyramid
(coefficient mu), so every wrench the solution uses is one a flat foot can exert: it pushes,
does not slide, and its centre of pressure stays inside the footprint. The mix is a
non-negative least-squares problem (a small ridge splits double support); the joint torques are
then tau = tau_full[6:] - sum_c J_c,joints^T w_c. What the contacts cannot supply (flight
frames that are not ballistic, a pull on the floor, a moment beyond the foot's edge) is the
residual, reported beside the torques: the retargeted clips are kinematic, not dynamic.

Velocities and accelerations come from the configurations by pinocchio's own difference (the
free flyer's tangent is the body-frame twist, what RNEA expects), smoothed and differentiated
by a Savitzky-Golay filter (mocap noise of a millimetre is metres per second squared at 50 Hz).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.optimize import lsq_linear
from scipy.signal import savgol_filter

Array = NDArray[np.float64]


@dataclass(frozen=True)
class InverseDynamics:
    tau_nm: Array  # (T, n) joint torques
    qvel_rad_s: Array  # (T, n) joint speeds
    wrench: Array  # (T, 2, 6) sole wrenches (force, moment), world-aligned, at the soles
    residual: Array  # (T, 6) base wrench no contact could supply [N, N m]


def tangent_velocities(model: pin.Model, q: Array, dt_s: float, window: int = 7
                       ) -> tuple[Array, Array]:
    """(v, a) (T, nv): forward differences of pinocchio's configuration difference, then a
    quadratic Savitzky-Golay filter over `window` frames (its value and its derivative)."""
    t = len(q)
    fwd = np.array([pin.difference(model, q[k], q[k + 1]) / dt_s for k in range(t - 1)])
    v = np.empty((t, model.nv))
    v[1:-1] = 0.5 * (fwd[1:] + fwd[:-1])
    v[0], v[-1] = fwd[0], fwd[-1]
    w = min(window, t if t % 2 else t - 1)
    if w < 3:
        return v, np.gradient(v, dt_s, axis=0)
    return (savgol_filter(v, w, 2, axis=0),
            savgol_filter(v, w, 2, deriv=1, delta=dt_s, axis=0))


def _pyramid(rot: Array, mu: float) -> Array:
    """(3, 4) unit edges of the friction pyramid of a contact whose frame is `rot`."""
    t1, t2, n = rot[:, 0], rot[:, 1], rot[:, 2]
    e = np.stack([n + mu * t1, n - mu * t1, n + mu * t2, n - mu * t2], axis=1)
    return e / np.linalg.norm(e, axis=0)


def _sole_wrench_basis(rot: Array, footprint: Array, mu: float) -> Array:
    """(6, 16) sole wrench (force, moment about the sole point, world-aligned) per unit of
    each corner's pyramid edges (4 corners x 4 edges)."""
    (x0, y0), (x1, y1) = footprint
    corners = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]]) @ rot.T
    e = _pyramid(rot, mu)
    cols = [np.concatenate([e[:, k], np.cross(r, e[:, k])]) for r in corners for k in range(4)]
    return np.stack(cols, axis=1)


def _solve_wrenches(jac: list[Array], rots: list[Array], contact: NDArray[np.bool_],
                    tau_base: Array, footprint: Array, mu: float, ridge: float
                    ) -> tuple[Array, Array]:
    """(2, 6) wrenches of the soles in contact and the (6,) residual."""
    on = [c for c in range(2) if contact[c]]
    w = np.zeros((2, 6))
    if not on:
        return w, -tau_base
    basis = [_sole_wrench_basis(rots[c], footprint[c], mu) for c in on]
    a = np.concatenate([jac[c][:, :6].T @ b for c, b in zip(on, basis, strict=True)], axis=1)
    scale = max(float(np.abs(tau_base).max()), 1.0)
    aug = np.vstack([a, np.sqrt(ridge) * np.eye(a.shape[1])])  # unknowns in units of scale
    rhs = np.concatenate([tau_base / scale, np.zeros(a.shape[1])])
    lam = lsq_linear(aug, rhs, bounds=(0.0, np.inf), method="bvls").x * scale
    for k, (c, b) in enumerate(zip(on, basis, strict=True)):
        w[c] = b @ lam[16 * k:16 * k + 16]
    return w, a @ lam - tau_base


def clip_inverse_dynamics(model: pin.Model, q: Array, dt_s: float, contact: NDArray[np.bool_],
                          sole_frames: tuple[str, str], armature_kgm2: Array,
                          footprint_m: Array, mu: float = 1.0, ridge: float = 1e-8
                          ) -> InverseDynamics:
    """`q` (T, nq): pinocchio configurations (free flyer first, quaternion x, y, z, w);
    `contact` (T, 2): the soles allowed to push (left, right); `armature_kgm2` (n,);
    `footprint_m` (2, 2, 2): each sole's footprint rectangle in its frame, (min, max) x (x, y)."""
    data = model.createData()
    frames = (model.getFrameId(sole_frames[0]), model.getFrameId(sole_frames[1]))
    v, a = tangent_velocities(model, q, dt_s)
    t, n = len(q), model.nv - 6
    tau = np.zeros((t, n))
    wrench, residual = np.zeros((t, 2, 6)), np.zeros((t, 6))
    for k in range(t):
        full = pin.rnea(model, data, q[k], v[k], a[k]).copy()
        full[6:] += armature_kgm2 * a[k, 6:]
        pin.computeJointJacobians(model, data, q[k])
        pin.updateFramePlacements(model, data)
        jac = [pin.getFrameJacobian(model, data, f, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
               for f in frames]
        rots = [data.oMf[f].rotation.copy() for f in frames]
        wrench[k], residual[k] = _solve_wrenches(jac, rots, contact[k], full[:6], footprint_m,
                                                 mu, ridge)
        tau[k] = full[6:] - sum(jac[c][:, 6:].T @ wrench[k, c] for c in range(2))
    return InverseDynamics(tau, v[:, 6:], wrench, residual)


def percentile_ratio(values: Array, limits: Array, pct: float = 95.0) -> Array:
    """Per joint, the pct-th percentile of |value| / limit over frames (T, n) -> (n,)."""
    return np.percentile(np.abs(values) / limits[None, :], pct, axis=0)
