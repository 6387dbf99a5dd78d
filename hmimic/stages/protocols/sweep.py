"""`sweep` (the paper's Fig. 4): the forward command ramped from 0 at 0.1 m/s^2; gait and tracking
per speed bin."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hmimic.eval import protocols as P
from hmimic.stages._files import json_records, save_fig, save_table
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import md_table, record_video
from hmimic.stages.protocols.context import Context

SWEEP_COLS = ["bin_m_s", "envs_alive", "falls", "gait", "command_m_s", "tracking_error_m_s",
              "speed_heading_m_s", "speed_world_x_m_s", "yaw_rate_deg_s", "step_freq_hz_l",
              "step_freq_hz_r", "stride_m", "duty", "double_support", "flight", "flight_kin",
              "clearance_m", "slip_m_s", "peak_force_bw", "cost_of_transport", "base_height_m",
              "trunk_pitch_deg"]


def run_sweep(ctx: Context, out: Path, envs: int, v_max: float | None, video: bool
              ) -> dict[str, Any]:
    from hmimic.viz.eval_plots import sweep_figure

    top = v_max if v_max is not None else ctx.cfg.env.commands.lin_vel_x[1]
    res = P.velocity_sweep(ctx.env(envs), ctx.act, top, joint_names=ctx.names)
    res["files"] = [save_table(res["table"], out / "sweep.parquet"),
                    save_table(res["series"], out / "sweep_series.parquet"),
                    save_fig(sweep_figure(res["series"], res["table"],
                                           f"{ctx.run.name}: velocity sweep 0-{top:g} m/s"),
                              out / "sweep.png")]
    if video:
        res["files"].append(record_video(ctx, res["recording"], out / f"sweep_0-{top:g}mps.mp4"))
    res["v_max"] = top
    return res


def _sweep_section(r: dict[str, Any]) -> list[str]:
    return ["## Velocity sweep (`sweep`, paper Fig. 4)", "",
            f"Forward command 0 -> {r['v_max']:g} m/s at 0.1 m/s^2 after 2 s of standing, "
            "zero lateral and yaw command. Per 0.25 m/s command bin (mean over the "
            "environments alive in it); stances by the sole force sensors (> 20 N), "
            "`flight_kin` by the kinematic rule; `peak_force_bw`: each stance's peak vertical "
            "force in body weights; `cost_of_transport`: the actuators' mean absolute power / "
            "(m g v); `trunk_pitch_deg` is the base (pelvis) pitch, positive forward:", "",
            md_table(r["table"], SWEEP_COLS), "",
            f"Detected gait transitions: {r['transitions'] or 'none'}", "",
            "![sweep](sweep.png)", ""]


def _summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"sweep": {"table": json_records(r["table"]), "transitions": r["transitions"],
                      "v_max": r["v_max"]}}


def _sweep_lines(sweep: dict[str, Any]) -> list[str]:
    rows = sweep.get("table", [])
    if not rows:
        return []
    out = ["", "| speed bin [m/s] | alive | falls | tracking error [m/s] | gait | steps/s "
           "| stride [m] |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        f = (r.get("step_freq_hz_l") or 0.0) + (r.get("step_freq_hz_r") or 0.0)
        stride = "-" if r.get("stride_m") is None else f"{r['stride_m']:.2f}"
        out.append(f"| {r['bin_m_s']} | {r['envs_alive']} | {r['falls']} | "
                   f"{r['tracking_error_m_s']:.2f} | {r['gait']} | {f:.2f} | {stride} |")
    return out


PROTOCOL = Protocol("sweep", lambda ctx, out, cfg, index: run_sweep(
    ctx, out, cfg.envs, cfg.v_max, cfg.video), _sweep_section, _summary, card=_sweep_lines)
