"""The evaluation's protocols, one module each: its run (the physics into tables, figures and
videos in the report folder), its report.md section and its summary.json part
(`base.Protocol`). PROTOCOLS holds them in the report's order; `hmimic evaluate --protocol`
takes their names. A new protocol is one module here and one line below."""

from __future__ import annotations

from hmimic.stages.protocols import (
    gait,
    push,
    sim2sim,
    sim2sim_sweep,
    stairs,
    stand,
    sweep,
    transitions,
    turn,
)
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.context import Context

PROTOCOLS: dict[str, Protocol] = {m.PROTOCOL.name: m.PROTOCOL for m in (
    sweep, gait, turn, push, stand, stairs, sim2sim, transitions, sim2sim_sweep)}

__all__ = ["PROTOCOLS", "Context", "Protocol"]
