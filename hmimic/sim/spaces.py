"""Observation and style-feature layouts (`ObservationSpec`: names, sizes, slices, scales,
left-right reflections), used by the env, the export (`policy.json`), the deploy runner
(through `policy.json`) and the evaluation's feature groups; the terms that fill them and the
paper's default lists are hmimic.sim.obs_terms. Also the batched rotation helpers and the gait
clock they share. Quaternions are (w, x, y, z) (see hmimic.skeleton.rotations). The helpers
are written against the array API (hmimic.sim.xp): NumPy arrays or torch tensors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.xp import array_namespace

Array = NDArray[np.float64]

GRAVITY_WORLD = np.array([0.0, 0.0, -1.0])
GAIT_CLOCK = "gait_clock_sin_cos"  # the observation term of the gait clock


@dataclass(frozen=True)
class Term:
    name: str  # unit and frame in the name
    size: int
    scale: float = 1.0  # the term enters as scale * value
    note: str = ""
    # its left-right reflection (the symmetry loss): a sign per component, "joints" (laid out
    # per joint: the joint map), or None (unknown)
    mirror: tuple[float, ...] | str | None = None


@dataclass(frozen=True)
class ObservationSpec:
    """An ordered list of terms: sizes, slices and scales of a flat observation vector."""

    terms: tuple[Term, ...]

    @property
    def size(self) -> int:
        return sum(t.size for t in self.terms)

    @property
    def names(self) -> list[str]:
        return [t.name for t in self.terms]

    def slices(self) -> dict[str, slice]:
        out, i = {}, 0
        for t in self.terms:
            out[t.name] = slice(i, i + t.size)
            i += t.size
        return out

    def compose(self, values: dict[str, Array]) -> Array:
        """(N, size) from one (N, term size) array per term name."""
        parts = [values[t.name] if t.scale == 1.0 else t.scale * values[t.name]
                 for t in self.terms]
        return array_namespace(*parts).concat(parts, axis=-1)

    def fields(self) -> list[dict]:
        """The layout as `policy.json` records it."""
        sl = self.slices()
        return [{"name": t.name, "start": sl[t.name].start, "size": t.size, "scale": t.scale}
                for t in self.terms]

    def notes(self) -> dict[str, str]:
        return {t.name: t.note for t in self.terms if t.note}


def quat_rotate_inverse(q_wxyz: Array, v: Array) -> Array:
    """R(q)^T v for batches: world vectors (..., 3) into the frame of q (..., 4)."""
    w = q_wxyz[..., :1]
    u = -q_wxyz[..., 1:]  # the conjugate rotates world -> body
    t = 2.0 * _cross(u, v)
    return v + w * t + _cross(u, t)


def quat_rotate(q_wxyz: Array, v: Array) -> Array:
    """R(q) v for batches: body vectors (..., 3) into the world."""
    w, u = q_wxyz[..., :1], q_wxyz[..., 1:]
    t = 2.0 * _cross(u, v)
    return v + w * t + _cross(u, t)


def _cross(a: Array, b: Array) -> Array:
    """a x b over the last axis, written out: np.cross spends most of its time on axis
    bookkeeping for the small batches of a policy step (2.5x slower at 64 x 3)."""
    return array_namespace(a, b).stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                                        a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                                        a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def projected_gravity(base_quat_wxyz: Array) -> Array:
    """Unit gravity direction in the base frame, (..., 3): R(q)^T (0, 0, -1), the negated
    last row of R(q), written out (a test checks it against quat_rotate_inverse)."""
    w, x, y, z = (base_quat_wxyz[..., i] for i in range(4))
    return array_namespace(base_quat_wxyz).stack(
        [2.0 * (w * y - x * z), -2.0 * (w * x + y * z), 2.0 * (x * x + y * y) - 1.0], axis=-1)


def gait_phase(t_s: Array, period_s: float) -> Array:
    """(N, 2) gait phase in [0, 1) of the left and right foot at times `t_s` (N,) [s]: the
    left foot's is t / period (mod 1), the right foot's half a period on."""
    xp = array_namespace(t_s)
    t_s = t_s if xp is not np else np.asarray(t_s, dtype=float)
    return foot_phases(xp.remainder(t_s / period_s, 1.0))


def foot_phases(left: Array) -> Array:
    """(N, 2) the left foot's phase (N,) and the right foot's, half a cycle on."""
    xp = array_namespace(left)
    return xp.stack([left, xp.remainder(left + 0.5, 1.0)], axis=-1)


def gait_clock(t_s: Array, period_s: float) -> Array:
    """(N, 2) sin and cos of 2 pi x the left foot's gait phase: the policy's clock input. The
    mirror image swaps the feet, half a period, so both components change sign."""
    return phase_clock(gait_phase(t_s, period_s)[..., 0])


def phase_clock(left: Array) -> Array:
    """(N, 2) sin and cos of 2 pi x the left foot's phase (N,)."""
    xp = array_namespace(left)
    angle = 2.0 * np.pi * left
    return xp.stack([xp.sin(angle), xp.cos(angle)], axis=-1)


def stack_transitions(features: Array, n: int) -> Array:
    """Critic input from a (T, d) sequence: rows (s_t, ..., s_t+n), shape (T - n, d (n + 1))."""
    t = features.shape[0] - n
    return array_namespace(features).concat([features[i:i + t] for i in range(n + 1)], axis=-1)
