"""`stairs`: blind stairs up and down at 0.5 m/s, per step height."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from hmimic.eval import protocols as P
from hmimic.sim.terrain import stairs_layout
from hmimic.stages._files import json_records, save_table
from hmimic.stages._sim import load_sim
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import STAIR_HEIGHTS_M, md_table
from hmimic.stages.protocols.context import Context


def run_stairs(ctx: Context, out: Path, envs: int, command: float = 0.5) -> dict[str, Any]:
    rows = []
    for h in STAIR_HEIGHTS_M:
        _, model, _ = load_sim(ctx.tp.resolved, ctx.cfg.env.sim, terrain="stairs",
                               stair_height_m=h)
        lay = stairs_layout(step_height_m=h)
        seconds = lay["end_x_m"] / command + 6.0
        rows.append({"step_height_mm": h * 1000} | P.stairs_trial(ctx.env(envs, model), ctx.act,
                                                                  lay, command, seconds))
    table = pd.DataFrame(rows)
    return {"table": table, "files": [save_table(table, out / "stairs.parquet")]}


def _stairs_section(r: dict[str, Any]) -> list[str]:
    return ["## Blind stairs (`stairs`)", "",
            "Six steps up (0.3 m deep), a 0.6 m landing, six down, at a 0.5 m/s command; "
            "success = past the last step without falling. Base height in the style "
            "feature and the fall check = height above the ground under the base.", "",
            md_table(r["table"]), ""]


def _summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"stairs": json_records(r["table"])}


PROTOCOL = Protocol("stairs", lambda ctx, out, cfg, index: run_stairs(ctx, out, cfg.envs),
                    _stairs_section, _summary)
