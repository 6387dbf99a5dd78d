"""Velocity commands: drawn per environment at reset and every `resample_s`.

`mode: uniform` draws the forward speed uniformly in `lin_vel_x` (capped by the curriculum's
`max_lin_vel_x`), with a share `stand_prob` of zero commands. `mode: reference` first draws a
motion label by the reference mix's probabilities and then a speed in that label's measured
range (stand: zero), so the commands ask for what the references show; the env then starts
reference-initialised episodes in a frame of the same label. With `ramp_prob` > 0, CommandRamp
lets a share of the forward speeds drawn rise (or fall) to their value at a limited rate, as a
joystick or a planner would, instead of jumping there.

Each mode is a named command term (`COMMAND_TERMS`, chosen by `env.commands.mode`): a draw of
the forward speeds, after the shared lateral-speed and yaw-rate draws. Adding one is one
function and one config line:

    @command_term("constant")
    def constant(sampler, rng, command, ids, hi):
        command[ids, 0] = hi

    env: {commands: {mode: constant}}
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hmimic.sim.env_config import CommandConfig

Array = NDArray[np.float64]
Draw = Callable[["CommandSampler", np.random.Generator, Array, NDArray[np.intp], float],
                "NDArray[np.intp] | None"]


@dataclass(frozen=True)
class CommandTerm:
    name: str
    draw: Draw  # forward speeds into command[ids, 0] (capped at hi); labels drawn, or None
    labelled: bool  # draws a motion label per command (reference-initialised resets use it)


#: mode name -> its forward-speed draw.
COMMAND_TERMS: dict[str, CommandTerm] = {}


def command_term(name: str, labelled: bool = False) -> Callable[[Draw], Draw]:
    """Register `draw(sampler, rng, command, ids, hi)` as the command mode `name`."""
    def register(draw: Draw) -> Draw:
        if name in COMMAND_TERMS:
            raise ValueError(f"command mode {name!r} is registered twice")
        COMMAND_TERMS[name] = CommandTerm(name, draw, labelled)
        return draw
    return register


class CommandSampler:
    def __init__(self, cfg: CommandConfig, dt_s: float, labels: list[str] | None = None,
                 label_p: Array | None = None,
                 speed_ranges: dict[str, tuple[float, float]] | None = None):
        self.cfg = cfg
        self.every = int(round(cfg.resample_s / dt_s))
        self.term = COMMAND_TERMS[cfg.mode]
        if self.term.labelled and (labels is None or label_p is None or speed_ranges is None):
            raise ValueError(f"env.commands.mode: {cfg.mode} needs reference motions")
        self.labels, self.label_p, self.speed_ranges = labels, label_p, speed_ranges

    def sample(self, rng: np.random.Generator, command: Array,
               ids: NDArray[np.intp]) -> NDArray[np.intp] | None:
        """Write new (vx, vy, yaw rate) commands into `command[ids]`; a labelled mode returns
        the label index drawn for each (else None)."""
        c = self.cfg
        hi = min(c.lin_vel_x[1], c.max_lin_vel_x)
        command[ids, 1] = rng.uniform(*c.lin_vel_y, size=len(ids))
        command[ids, 2] = rng.uniform(*c.yaw_rate, size=len(ids))
        return self.term.draw(self, rng, command, ids, hi)

    def resample_due(self, rng: np.random.Generator, command: Array, steps: NDArray[np.int_]
                     ) -> tuple[NDArray[np.intp], NDArray[np.intp] | None]:
        """New commands for the environments whose episode step is a multiple of the period;
        returns their ids and, in reference mode, the label index drawn for each."""
        due = np.flatnonzero((steps % self.every == 0) & (steps > 0))
        labels = self.sample(rng, command, due) if len(due) else None
        return due, labels


@command_term("uniform")
def uniform(sampler: CommandSampler, rng: np.random.Generator, command: Array,
            ids: NDArray[np.intp], hi: float) -> None:
    """vx uniform in lin_vel_x (capped at max_lin_vel_x), a share stand_prob of zero
    commands."""
    c = sampler.cfg
    command[ids, 0] = rng.uniform(c.lin_vel_x[0], hi, size=len(ids))
    if c.stand_prob > 0:
        stand = ids[rng.random(len(ids)) < c.stand_prob]
        command[stand] = 0.0


@command_term("reference", labelled=True)
def reference(sampler: CommandSampler, rng: np.random.Generator, command: Array,
              ids: NDArray[np.intp], hi: float) -> NDArray[np.intp]:
    """A motion label by the reference mix, then vx in its speed range (stand: 0)."""
    assert sampler.labels is not None and sampler.label_p is not None
    assert sampler.speed_ranges is not None
    lab = rng.choice(len(sampler.labels), size=len(ids), p=sampler.label_p)
    for li, name in enumerate(sampler.labels):
        sel = ids[lab == li]
        lo_v, hi_v = sampler.speed_ranges[name]
        command[sel, 0] = np.minimum(rng.uniform(lo_v, hi_v, size=len(sel)), hi)
        if name == "stand":
            command[sel] = 0.0
    return lab


class CommandRamp:
    """Forward-speed commands that approach their drawn value at a rate drawn per ramp in
    `ramp_accel_m_s2`, for a share `ramp_prob` of the draws (the others jump to it)."""

    def __init__(self, cfg: CommandConfig, n: int, dt_s: float):
        self.cfg, self.dt = cfg, dt_s
        self.target_m_s = np.zeros(n)  # the drawn forward speed each ramp heads for
        self.rate_m_s2 = np.zeros(n)  # 0: no ramp under way

    def start(self, rng: np.random.Generator, command: Array, ids: NDArray[np.intp],
              from_m_s: Array) -> None:
        """The forward speeds just drawn into `command[ids]` become targets; a share ramp_prob
        of them restart from `from_m_s` (per id). Draws nothing when ramp_prob is 0."""
        self.target_m_s[ids] = command[ids, 0]
        self.rate_m_s2[ids] = 0.0
        if self.cfg.ramp_prob <= 0.0 or len(ids) == 0:
            return
        pick = rng.random(len(ids)) < self.cfg.ramp_prob
        sel = ids[pick]
        self.rate_m_s2[sel] = rng.uniform(*self.cfg.ramp_accel_m_s2, size=len(sel))
        command[sel, 0] = from_m_s[pick]

    def advance(self, command: Array) -> None:
        """One policy step of every ramp under way: command vx moves toward its target."""
        if not self.rate_m_s2.any():
            return
        dv = self.rate_m_s2 * self.dt
        command[:, 0] += np.clip(self.target_m_s - command[:, 0], -dv, dv)
