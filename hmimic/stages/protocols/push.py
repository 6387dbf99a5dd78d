"""`push`: the push matrix (direction x magnitude) standing and at the given speeds, with the
recovery steps and the no-step bound."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.eval import protocols as P
from hmimic.sim.env import VecEnv
from hmimic.stages._files import json_records, save_fig, save_table
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import (
    PUSH_MAGNITUDES,
    md_table,
    no_step_line,
    pct,
    record_video,
)
from hmimic.stages.protocols.context import Context


def run_push(ctx: Context, out: Path, reps: int, video: bool,
             speeds: tuple[float, ...] = (0.5,)) -> dict[str, Any]:
    from hmimic.viz.eval_plots import push_heatmap

    n = len(P.DIRECTIONS) * len(PUSH_MAGNITUDES) * reps
    tables, files = {}, []
    for v in (0.0, *speeds):
        name = "stand" if v == 0.0 else f"walk_{v:g}"
        # beyond a walk the command ramps up at 0.5 m/s^2 and the kick comes 3 s after it peaks
        ramped = v > 1.0
        t = P.push_matrix(ctx.env(n), ctx.act, PUSH_MAGNITUDES, reps, v,
                          push_at_s=v / 0.5 + 3.0 if ramped else 3.0,
                          accel_m_s2=0.5 if ramped else None)
        tables[name] = t
        files += [save_table(t, out / f"push_{name}.parquet"),
                  save_fig(push_heatmap(t, f"{ctx.run.name}: survival after a push, {name}"),
                            out / f"push_{name}.png")]
    if video:
        files.append(_push_video(ctx, out))
    return {"tables": tables, "files": files, "reps": reps, "no_step": ctx.no_step}


def _push_video(ctx: Context, out: Path) -> str:
    """Standing, then a 0.5 m/s push every 3 s from forward, left, back, right."""
    dirs = [0.0, np.pi / 2, np.pi, -np.pi / 2]

    def kick(e: VecEnv, t: int) -> None:
        k, r = divmod(t, int(round(3.0 / e.dt)))
        if r == 0 and 1 <= k <= len(dirs):
            a = dirs[k - 1]
            e.kick(np.arange(e.n), np.array([[0.5 * np.cos(a), 0.5 * np.sin(a)]]))
    env = ctx.env(1)
    rec = P.record(env, ctx.act, P.constant((0.0, 0.0, 0.0), 1), int(15.0 / env.dt), (kick,))
    return record_video(ctx, rec, out / "push_stand_0.5mps.mp4")


def _push_section(res: dict[str, Any]) -> list[str]:
    out = ["## Push recovery (`push`)", "",
           f"One velocity kick at t = 3 s per episode, relative to the robot's heading, "
           f"{res['reps']} episodes per cell; survival = no fall in the 5 s after.", ""]
    for name, t in res["tables"].items():
        piv = _direction_pivot(t, "survival")
        out += [f"### {name}", "", md_table(piv, digits=2), "",
                f"![push {name}](push_{name}.png)", ""]
        if name == "stand" and "first_step_s_median" in t:
            out += _step_response(t)
        if name == "stand" and "no_step" in res:
            out += no_step_line(res["no_step"])
    return out


def _direction_pivot(t: pd.DataFrame, values: str) -> pd.DataFrame:
    """A push table as direction rows (the protocol's order) x magnitude columns."""
    piv = t.pivot(index="direction", columns="magnitude_m_s", values=values)
    piv = piv.loc[list(t["direction"].unique())]
    piv.columns = [f"{c:.1f}" for c in piv.columns]
    return piv.reset_index()


def _step_response(t: pd.DataFrame) -> list[str]:
    """Standing: whether the robot stepped after the kick and how late (from the sole force
    sensors; a robot that only leans shows no step)."""
    cell = t.assign(response=[
        f"{st:.0%} / {fs:.2f}" if np.isfinite(fs) else f"{st:.0%} / -"
        for st, fs in zip(t["stepped"], t["first_step_s_median"], strict=True)])
    piv = _direction_pivot(cell, "response")
    return ["Recovery steps while standing: episodes that took a step after the kick / median "
            "delay from the kick to the first liftoff [s] (a sole lifted and set down again, "
            "from the sole force sensors).", "", md_table(piv), ""]


def _summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"push": {k: json_records(v) for k, v in r["tables"].items()},
            "push_no_step_bound": r["no_step"]}


def _push_lines(push: dict[str, Any]) -> list[str]:
    out = []
    for cmd, rows in push.items():
        if not isinstance(rows, list) or not rows or "survival" not in rows[0]:
            continue
        low = [r for r in rows if r["magnitude_m_s"] <= 0.5 + 1e-9]
        bad = [r for r in low if r["survival"] < 0.95]
        out.append(f"- push matrix ({cmd}): {len(bad)} of {len(low)} cells up to 0.5 m/s "
                   f"below 95 % survival; a step in some episode of "
                   f"{pct(sum(r['stepped'] > 0 for r in rows) / len(rows))} of its cells")
    return out


PROTOCOL = Protocol("push", lambda ctx, out, cfg, index: run_push(
    ctx, out, cfg.push_reps, cfg.video, cfg.push_speeds_m_s), _push_section, _summary,
    card=_push_lines)
