"""Left-right mirrored reference clips (the sagittal plane y = 0 of the robot's base frame).

The joint map comes from the model's geometry, not from names: at the nominal configuration each
joint's mirror is the joint whose anchor is its reflection (itself on the mid-plane). A rotation
about axis a by q, reflected, is a rotation about M a by -q (M = diag(1, -1, 1)); so the mirror
joint's angle is -q where its axis equals M a (roll, yaw) and +q where it equals -M a (pitch).
The base: position and linear velocity have y negated, the quaternion (w, x, y, z) becomes
(w, -x, y, -z), the angular velocity (a pseudo-vector) (-wx, wy, -wz); the feet swap sides.

The same reflection of the policy's observation and action (`observation_mirror`,
`action_mirror`) serves the actor's symmetry loss (hmimic.rl.symmetry)."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.sim.reference import ClipArrays
from hmimic.sim.spaces import ObservationSpec

Array = NDArray[np.float64]
M = np.array([1.0, -1.0, 1.0])


def mirror_map(model: mujoco.MjModel, tol_m: float = 2e-3) -> tuple[NDArray[np.intp], Array]:
    """(perm, sign) over the actuated (hinge) joints in qpos order: mirrored q = sign * q[perm]."""
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    hinges = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    anchor = np.array([d.xanchor[j] for j in hinges])
    axis = np.array([d.xmat[model.jnt_bodyid[j]].reshape(3, 3) @ model.jnt_axis[j]
                     for j in hinges])
    perm, sign = np.empty(len(hinges), dtype=np.intp), np.empty(len(hinges))
    for i in range(len(hinges)):
        dist = np.linalg.norm(anchor - anchor[i] * M, axis=1)
        dots = axis @ (axis[i] * M)
        # a joint at the reflected anchor whose axis is the reflected one (several joints can
        # share an anchor, e.g. a waist's roll and pitch)
        ok = np.flatnonzero((dist <= tol_m) & (np.abs(np.abs(dots) - 1.0) <= 1e-3))
        if len(ok) == 0:
            raise ValueError(f"joint {model.joint(hinges[i]).name}: no joint at its reflected "
                             f"anchor (nearest {dist.min() * 100:.1f} cm off) with the "
                             "reflected axis; the model is not left-right symmetric")
        k = int(ok[np.argmin(dist[ok])])
        perm[i], sign[i] = k, -1.0 if dots[k] > 0 else 1.0
    return perm, sign


def mirror_clip(c: ClipArrays, perm: NDArray[np.intp], sign: Array) -> ClipArrays:
    """The clip reflected left-right (a new name `<name>_mirror`, same label)."""
    q = c.root_quat_wxyz * np.array([1.0, -1.0, 1.0, -1.0])
    return dataclasses.replace(
        c, name=f"{c.name}_mirror", root_pos_m=c.root_pos_m * M, root_quat_wxyz=q,
        root_lin_vel_world=c.root_lin_vel_world * M,
        root_ang_vel_world=-c.root_ang_vel_world * M,
        q=c.q[:, perm] * sign, dq=c.dq[:, perm] * sign,
        feet_pos_world_m=c.feet_pos_world_m[:, ::-1] * M)


def observation_mirror(spec: ObservationSpec, perm: NDArray[np.intp], sign: Array
                       ) -> tuple[NDArray[np.intp], Array]:
    """(index, sign) over a policy observation laid out by `spec`: the observation of the
    mirrored state is sign * obs[index]. Raises on a term whose reflection is not known."""
    index, out_sign = np.arange(spec.size), np.ones(spec.size)
    slices = spec.slices()
    for t in spec.terms:
        sl = slices[t.name]
        if t.mirror == "joints":
            if t.size != len(perm):
                raise ValueError(f"observation term {t.name}: {t.size} entries for "
                                 f"{len(perm)} joints")
            index[sl], out_sign[sl] = sl.start + perm, sign
        elif isinstance(t.mirror, tuple) and len(t.mirror) == t.size:
            out_sign[sl] = t.mirror
        else:
            raise ValueError(f"observation term {t.name}: no known left-right reflection")
    return index, out_sign


def action_mirror(perm: NDArray[np.intp], sign: Array, offset_q: Array, scale_q: Array
                  ) -> tuple[NDArray[np.intp], Array, Array]:
    """(index, gain, bias) over policy actions (target = offset + scale * a): the action whose
    joint targets mirror those of a is gain * a[index] + bias (exact for any offset and
    per-joint scale, also when the a = 0 pose is itself not symmetric)."""
    offset_q, scale_q = np.asarray(offset_q, dtype=float), np.asarray(scale_q, dtype=float)
    gain = sign * scale_q[perm] / scale_q
    bias = (sign * offset_q[perm] - offset_q) / scale_q
    return perm, gain, bias
