"""Contact-point slip: how fast a foot's own material moves where it touches the terrain.

The gait protocol's stance slip is the speed of the sole site (the sole's centre), which also
moves when a flat foot rolls over its toe edge at push-off without sliding. The material point
at a contact does not: its velocity is the foot body's Jacobian at the contact position times
qvel, here weighted by each contact's normal force.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.sim.backend import STATE_SPEC

Array = NDArray[np.float64]


def contact_point_speed(model: mujoco.MjModel, data: mujoco.MjData, geoms: Sequence[int],
                        body: int) -> float:
    """Normal-force-weighted mean horizontal speed [m/s] of `body`'s material points at the
    contacts of `geoms` (`data` after mj_forward); NaN when none of them touches."""
    jacp = np.zeros((3, model.nv))
    force = np.zeros(6)
    num = den = 0.0
    for i in range(data.ncon):
        c = data.contact[i]
        if c.geom1 not in geoms and c.geom2 not in geoms:
            continue
        mujoco.mj_contactForce(model, data, i, force)
        mujoco.mj_jac(model, data, jacp, None, c.pos, body)
        v = jacp @ data.qvel
        num += abs(force[0]) * float(np.hypot(v[0], v[1]))
        den += abs(force[0])
    return num / den if den > 0.0 else float("nan")


def feet_contact_slip(models: Sequence[mujoco.MjModel], states: Array,
                      feet: tuple[Sequence[int], Sequence[int]],
                      scratch: mujoco.MjData) -> Array:
    """(N, 2) contact-point speed of the left and right foot of each environment's full-physics
    state (`feet`: each foot's sole geoms, all on one body; `scratch`: an MjData of the same
    model structure)."""
    bodies = [int(models[0].geom_bodyid[g[0]]) for g in feet]
    out = np.full((len(states), 2), np.nan)
    for i, (m, s) in enumerate(zip(models, states, strict=True)):
        mujoco.mj_setState(m, scratch, s, STATE_SPEC)
        mujoco.mj_forward(m, scratch)
        for f in range(2):
            out[i, f] = contact_point_speed(m, scratch, feet[f], bodies[f])
    return out
