"""`transitions` (issue 39): its run, files, summary and report section.

The sweep up to the top speed and back down (hmimic.eval.transitions.sweep_up_down), the step
sequences (`step_transitions`), and the gaits against speed beside the reference: the walk clips
and the run clips' fit (hmimic.eval.run_fit), by the same kinematic rule as the gait protocol."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.eval import transitions as T
from hmimic.eval.gait import DEFAULT_RULE
from hmimic.eval.protocols import detect_transitions, reference_metrics
from hmimic.eval.run_fit import run_reference_fit
from hmimic.stages._files import json_records, save_fig, save_table
from hmimic.stages._sim import load_reference
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import md_table, record_video

COLS = ["phase", "bin_m_s", "envs_alive", "falls", "gait", "command_m_s", "speed_heading_m_s",
        "step_freq_hz_l", "step_freq_hz_r", "stride_m", "duty", "flight", "peak_force_bw",
        "cost_of_transport", "clearance_m", "slip_m_s", "yaw_rate_deg_s"]


def reference_by_speed(index: Path | None, names: list[str], q_lo: np.ndarray,
                       q_hi: np.ndarray) -> tuple[dict[str, Any] | None, pd.DataFrame | None]:
    """The run clips' fit and the walk clips' gait numbers (kinematic rule), from an index."""
    if index is None or not index.is_file():
        return None, None
    rows = []
    for c in load_reference(index).clips:
        if c.label in ("walk", "run"):
            m = reference_metrics(c, DEFAULT_RULE, names, q_lo, q_hi)
            rows.append({"clip": c.name, "label": c.label, **m,
                         "speed_m_s": m["command_m_s"]})
    runs = [r for r in rows if r["label"] == "run"]
    fit = run_reference_fit(runs) if len(runs) >= 2 else None
    walks = pd.DataFrame([r for r in rows if r["label"] == "walk"])
    return fit, walks


def run_transitions(ctx: Any, out: Path, envs: int, episodes: int, v_max: float | None,
                    index: Path | None, video: bool, video_fn: Any = None) -> dict[str, Any]:
    from hmimic.viz.eval_plots import gait_speed_figure, sweep_figure

    bands = ctx.cfg.env.commands.label_speed_m_s or {}
    top = v_max if v_max is not None else max([hi for _, hi in bands.values()] or
                                              [ctx.cfg.env.commands.lin_vel_x[1]])
    res = T.sweep_up_down(ctx.env(envs), ctx.act, top, joint_names=ctx.names)
    res["steps"] = T.step_transitions(ctx.env(episodes), ctx.act, joint_names=ctx.names)
    res["run_fit"], walks = reference_by_speed(index, ctx.names, ctx.model.jnt_range[1:, 0],
                                               ctx.model.jnt_range[1:, 1])
    res["saturation"] = hold_saturation(ctx, res)
    up = res["table"][res["table"]["phase"] == "up"] if not res["table"].empty else res["table"]
    res["transitions"] = detect_transitions(up.reset_index(drop=True))
    res["v_max"] = top
    name = ctx.run.name
    res["files"] = [save_table(res["table"], out / "transitions_sweep.parquet"),
                    save_table(res["series"], out / "transitions_series.parquet"),
                    save_table(res["stood_again"], out / "transitions_stood.parquet"),
                    save_table(res["steps"]["table"], out / "transitions_steps.parquet"),
                    save_table(res["steps"]["segments"], out / "transitions_segments.parquet"),
                    save_table(res["saturation"], out / "transitions_saturation.parquet"),
                    save_fig(sweep_figure(res["series"], res["table"],
                                          f"{name}: sweep 0 -> {top:g} -> 0 m/s at 0.1 m/s^2"),
                             out / "sweep_updown.png"),
                    save_fig(gait_speed_figure(res["table"], res["run_fit"], walks,
                                               f"{name}: gait against speed"),
                             out / "gait_vs_speed.png")]
    if video and video_fn is not None:
        res["files"].append(video_fn(ctx, res["recording"], out / f"sweep_0-{top:g}-0mps.mp4"))
    return res


def hold_saturation(ctx: Any, res: dict[str, Any]) -> pd.DataFrame:
    """Per joint over the top hold (all environments alive): the share of steps whose torque
    sits on the actuator law's envelope (hmimic.sim.actuators.saturation), the share at 95 % of
    the velocity limit or more, and the 95th percentiles of |torque| / effort and |speed| /
    velocity limit."""
    from hmimic.sim.actuators import effort_limits, saturation

    rec, sch = res["recording"], res["schedule_s"]
    a, b = int(round(sch["top_at"] / rec.dt_s)), int(round(sch["down_at"] / rec.dt_s))
    live = rec.alive[a:b]
    tau, qv = rec.joint_torque_nm[a:b][live], rec.qvel[a:b][live]  # (K, nu)
    v_max, eff = ctx.robot.v_max, effort_limits(ctx.model)
    if len(tau) == 0:
        return pd.DataFrame({"joint": ctx.names})
    sat = saturation(ctx.model, tau, qv)
    return pd.DataFrame({"joint": ctx.names, "torque_on_envelope": sat.mean(axis=0),
                         "speed_over_95pct": (np.abs(qv) >= 0.95 * v_max).mean(axis=0),
                         "torque_p95_ratio": np.percentile(np.abs(tau) / eff, 95, axis=0),
                         "speed_p95_ratio": np.percentile(np.abs(qv) / v_max, 95, axis=0)})


def summarize_transitions(r: dict[str, Any]) -> dict[str, Any]:
    from hmimic.eval.targets import all_gait_checks

    stood = r["stood_again"]
    s = {"table": json_records(r["table"]), "hold": r["hold"], "falls": r["falls"],
            "v_max": r["v_max"], "transitions": r["transitions"],
            "stood_again": json_records(stood),
            "stood_within_3s": int((stood["settle_s"] <= 3.0).sum()),
            "steps": json_records(r["steps"]["table"]),
            "segments": json_records(r["steps"]["segments"]), "run_fit": r["run_fit"],
            "saturation_at_top": json_records(r["saturation"]),
            "schedule_s": r["schedule_s"]}
    return s | {"targets": all_gait_checks(s)}


def transitions_section(r: dict[str, Any], md_table: Any) -> list[str]:
    s = summarize_transitions(r)
    stood = r["stood_again"]
    fit = r["run_fit"]
    fit_line = ("Run clips' fit (kinematic rule): step frequency per foot "
                f"{fit['step_freq_hz']['intercept']:.2f} + {fit['step_freq_hz']['slope']:.3f} v "
                f"Hz (residual std {fit['step_freq_hz']['residual_std']:.3f}), stride "
                f"{fit['stride_m']['intercept']:.2f} + {fit['stride_m']['slope']:.3f} v m "
                f"({fit['stride_m']['residual_std']:.3f}); clips {', '.join(fit['clips'])}."
                if fit else "No run clips in the index: no run fit.")
    return ["## Transitions (`transitions`, issue 39)", "",
            f"Forward command 0 -> {r['v_max']:g} m/s at 0.1 m/s^2, held "
            f"{r['hold']['seconds']:g} s, back to 0 at the same rate, then 0 for 5 s. Gaits "
            "by the force rule (stand: no steps; walk: flight < 5 %; run: >= 20 %; mixed "
            f"between). Falls: {s['falls']} of {len(stood)}. Mean speed along the heading "
            f"over the top hold: {r['hold']['speed_heading_m_s']:.2f} m/s "
            f"({r['hold']['envs_alive']} environments). Stood again (no touchdown for 2 s) "
            f"within 3 s of the zero command: {s['stood_within_3s']} of {len(stood)}.", "",
            md_table(r["table"], COLS), "",
            f"Gait changes on the way up: {r['transitions'] or 'none'}. {fit_line}", "",
            "Issue 39's targets on this protocol (hmimic.eval.targets.all_gait_checks): "
            + ", ".join(f"{k} {'met' if v else 'missed'}" for k, v in s["targets"].items()
                        if isinstance(v, bool)) + ".", "",
            "Step sequences (each value held 5 s; speed and gait over each segment's last "
            "3 s):", "", md_table(r["steps"]["table"]), "",
            md_table(r["steps"]["segments"]), "",
            "Actuators over the top hold, the ten joints most often on the torque envelope "
            "(`transitions_saturation.parquet` has all):", "",
            md_table(r["saturation"].sort_values("torque_on_envelope", ascending=False)
                     .head(10)) if "torque_on_envelope" in r["saturation"] else "(none alive)",
            "",
            "![sweep up and down](sweep_updown.png)", "",
            "![gait against speed](gait_vs_speed.png)", ""]


def _transitions_lines(t: dict[str, Any]) -> list[str]:
    """Issue 39's transitions protocol: the sweep up and down, the hold, the step sequences and
    its targets, met or missed."""
    hold = t["hold"]
    steps = ", ".join(f"{r['sequence']} {r['survived']}/{r['episodes']}" for r in t["steps"])
    met = [k for k, v in t.get("targets", {}).items() if v is True]
    missed = [k for k, v in t.get("targets", {}).items() if v is False]
    return [f"- transitions: sweep 0 -> {t['v_max']:g} -> 0 m/s, {t['falls']} falls of "
            f"{len(t['stood_again'])}; mean speed over the top hold "
            f"{hold['speed_heading_m_s']:.2f} m/s; stood again within 3 s: "
            f"{t['stood_within_3s']} of {len(t['stood_again'])}; step sequences survived: "
            f"{steps}; gait changes on the way up: "
            + (", ".join(f"{x['from']} -> {x['to']} at {x['at_bin_m_s']}"
                         for x in t["transitions"]) or "none"),
            f"- issue 39 targets met: {', '.join(met) or 'none'}; missed: "
            f"{', '.join(missed) or 'none'}"]


PROTOCOL = Protocol("transitions", lambda ctx, out, cfg, index: run_transitions(
    ctx, out, cfg.envs, cfg.transition_episodes, cfg.v_max, index, cfg.video, record_video),
    lambda r: transitions_section(r, md_table),
    lambda r: {"transitions": summarize_transitions(r)}, card=_transitions_lines)
