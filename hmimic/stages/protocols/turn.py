"""`turn`: yaw-rate tracking standing and at speed."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.eval import protocols as P
from hmimic.stages._files import json_records, save_fig, save_table
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import md_table
from hmimic.stages.protocols.context import Context


def run_turn(ctx: Context, out: Path, v_max: float | None, reps: int = 2) -> dict[str, Any]:
    """Yaw-rate tracking standing and at 0.8 of the top speed, over the trained yaw range."""
    from hmimic.viz.eval_plots import turn_figure

    c = ctx.cfg.env.commands
    top = v_max if v_max is not None else min(c.lin_vel_x[1], c.max_lin_vel_x, 1.0)
    speeds = np.array([0.0, round(0.8 * top, 2)])
    yaw = np.unique(np.round(np.linspace(c.yaw_rate[0], c.yaw_rate[1], 5), 4))
    res = P.turn_tracking(ctx.env(len(speeds) * len(yaw) * reps), ctx.act, speeds, yaw, reps)
    res["files"] = [save_table(res["table"], out / "turn.parquet"),
                    save_fig(turn_figure(res["table"], f"{ctx.run.name}: yaw-rate tracking"),
                              out / "turn.png")]
    return res


def _turn_section(r: dict[str, Any]) -> list[str]:
    return ["## Yaw-rate tracking (`turn`)", "",
            "From 2 s of standing: forward speed ramped at 0.5 m/s^2, yaw rate stepped; "
            "the base's world yaw rate over the last 6 s. Fit per speed: measured = gain "
            "x commanded + bias (gain 1, bias 0: perfect).", "",
            md_table(r["table"]), "", md_table(pd.DataFrame(r["fit"])), "",
            "![turn](turn.png)", ""]


def _summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"turn": {"table": json_records(r["table"]), "fit": r["fit"]}}


PROTOCOL = Protocol("turn", lambda ctx, out, cfg, index: run_turn(ctx, out, cfg.v_max),
                    _turn_section, _summary)
