"""A gait clock that follows the command's speed (env.gait.cadence): a cadence table of rows
(speed [m/s], gait cycle [s], stance fraction), linear in the speed between rows and held
beyond them; the left foot's phase advances by dt / cycle at each policy step under a moving
command and holds under a standing one (the right foot is half a cycle on,
hmimic.sim.spaces.foot_phases). The fixed-period clock (env.gait.clock_period_s) reads the
episode's time instead (hmimic.sim.spaces.gait_phase).

Why: a clock at one period asks for one cadence at every speed, but a person's changes with
speed (the clips: 0.9 Hz strides walking at 0.3-1.05 m/s, 1.1-1.3 Hz brisk, 1.25-1.47 Hz
running at 2.4-3.7 m/s) and so does the share of the cycle each foot is down (0.56-0.59
walking, 0.18-0.29 running: a flight phase)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Cadence = tuple[tuple[float, float, float], ...]


def cadence_at(rows: Cadence, speed_m_s: Array) -> tuple[Array, Array]:
    """(gait cycle [s], stance fraction), each (N,), at the speeds (N,)."""
    table = np.asarray(rows, dtype=np.float64)
    return (np.interp(speed_m_s, table[:, 0], table[:, 1]),
            np.interp(speed_m_s, table[:, 0], table[:, 2]))


def advance(phase: Array, speed_m_s: Array, dt_s: float, rows: Cadence,
            min_speed_m_s: float) -> Array:
    """The left foot's phase in [0, 1) one policy step on: + dt / cycle(speed) where the
    speed is at least `min_speed_m_s`, unchanged below it."""
    cycle, _ = cadence_at(rows, speed_m_s)
    moving = speed_m_s >= min_speed_m_s
    return np.where(moving, np.mod(phase + dt_s / cycle, 1.0), phase)


def stance_targets(rows: Cadence, speed_m_s: Array, min_speed_m_s: float) -> Array:
    """(N, 1) the stance fraction the contact term scores against: the cadence's at a moving
    command, 1 at a standing one (both feet down all the time)."""
    _, stance = cadence_at(rows, speed_m_s)
    return np.where(speed_m_s >= min_speed_m_s, stance, 1.0)[:, None]
