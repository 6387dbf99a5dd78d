"""`gait`: the policy at each clip's speed beside the retargeted clip; the walking targets, W-1,
the posture gaps and gait frames."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.errors import HmimicError
from hmimic.eval import protocols as P
from hmimic.eval.gait import ContactRule
from hmimic.eval.wasserstein import distance_table
from hmimic.stages._files import json_records, save_fig, save_table
from hmimic.stages._sim import load_reference
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import md_table
from hmimic.stages.protocols.context import Context

GAIT_KEYS = ["step_freq_hz", "stride_m", "duty", "double_support", "flight", "duty_force",
             "flight_force", "clearance_m",
             "slip_m_s", "slip_early_m_s", "slip_mid_m_s", "slip_late_m_s", "contact_slip_m_s",
             "contact_slip_late_m_s", "speed_heading_m_s", "yaw_rate_deg_s", "yaw_sway_deg",
             "step_time_asym", "step_length_asym", "base_height_m", "trunk_pitch_deg",
             "amplitude_rad_LARM", "amplitude_rad_RARM", "amplitude_rad_LLEG",
             "amplitude_rad_CHEST", "near_limit_max", "joints_near_limit_over_20pct"]


def run_gait(ctx: Context, out: Path, index: Path, reps: int, seed: int, video: bool = False,
             heading_hold_gain: float | None = None) -> dict[str, Any]:
    from hmimic.eval.rollout import heading_hold
    from hmimic.viz.eval_plots import gait_bars

    ref = load_reference(index)
    # the forward gaits only: a stand has no speed to match, a sidestep moves across its heading
    clips = [c for c in ref.clips if c.label not in ("stand", "sidestep")]
    hooks = (heading_hold(heading_hold_gain),) if heading_hold_gain else ()
    res = P.gait_vs_reference(ctx.env, ctx.act, clips, reps, ctx.names, hooks=hooks,
                              knees=ctx.knees)
    res["heading_hold_gain"] = heading_hold_gain
    labels = {c.name: c.label for c in clips}
    w1 = pd.DataFrame(distance_table(res["policy_features"], res["reference_features"], labels,
                                     len(ctx.names), seed=seed))
    keys = ["step_freq_hz", "stride_m", "clearance_m", "slip_m_s", "duty", "amplitude_rad_LARM"]
    res["w1"] = w1
    res["files"] = [save_table(res["table"], out / "gait.parquet"),
                    save_table(w1, out / "w1.parquet"),
                    save_table(res["joint_gaps"], out / "joint_gaps.parquet"),
                    save_fig(gait_bars(res["table"], keys, f"{ctx.run.name}: gait vs reference"),
                              out / "gait.png")]
    if video:
        res["files"] += _gait_frames(ctx, res, clips, out)
    return res


def _gait_frames(ctx: Context, res: dict[str, Any], clips: list[Any], out: Path) -> list[str]:
    """Per walk or run clip: rendered frames of the policy at the clip's speed above the clip's
    own (`gait_frames_CLIP.png`); clips whose policy environment fell are skipped."""
    from hmimic.viz.gait_frames import gait_frames_figure

    rec, (start, stop), reps = res["recording"], res["window"], res["reps"]
    files = []
    for k, c in enumerate(clips):
        w = rec.env(k * reps, start, stop)
        if c.label not in ("walk", "run") or len(w["q"]) < stop - start:
            continue
        pol = np.concatenate([w["base_pos_m"], w["base_quat_wxyz"], w["q"]], axis=1)
        ref = np.concatenate([c.root_pos_m, c.root_quat_wxyz, c.q], axis=1)
        speed = float(w["command"][:, 0].mean())
        rows = [(f"policy, {speed:.2f} m/s", pol, w["sole_pos_world_m"], rec.dt_s),
                (f"reference\n{c.name}", ref, c.feet_pos_world_m, 1.0 / c.fps)]
        try:
            fig = gait_frames_figure(ctx.model, rows, ContactRule())
        except Exception as e:  # noqa: BLE001 (no GL context)
            raise HmimicError(f"rendering unavailable ({e}); set MUJOCO_GL=egl") from None
        files.append(save_fig(fig, out / f"gait_frames_{c.name}.png"))
    return files


def _joint_gap_text(gaps: pd.DataFrame | None, top: int = 5) -> list[str]:
    """The joints whose posture differs most from each clip's (hmimic.eval.posture.joint_gaps)."""
    if gaps is None or gaps.empty:
        return []
    head = gaps.groupby("clip", sort=False).head(top)
    return ["The joints farthest from the reference posture, per clip (`z`: mean difference "
            "in reference standard deviations, at least 0.05 rad; all joints in "
            "`joint_gaps.parquet`):", "", md_table(head), ""]


def _gait_section(res: dict[str, Any]) -> list[str]:
    t = res["table"]
    rows = []
    for _, r in t.iterrows():
        for who in ("ref", "policy"):
            row = {"clip": r["clip"], "who": who, "command_m_s": r["command_m_s"],
                   "gait": r[f"gait_{who}"],
                   "survived": r["survived"] if who == "policy" else "-"}
            row |= {k: r.get(f"{k}_{who}", float("nan")) for k in GAIT_KEYS}
            rows.append(row)
    side = pd.DataFrame(rows)
    w1 = res["w1"]
    if w1.empty:
        w1_text = "(no policy frames in the analysed window: every environment fell)"
    else:
        piv = w1.pivot_table(index="reference", columns="group", values="w1_mean", sort=False)
        floor = w1[w1["group"] == "all"][["reference", "floor_mean", "floor_std", "w1_std"]]
        w1_text = md_table(piv.reset_index().merge(floor, on="reference"))
    hold = res.get("heading_hold_gain")
    mode = ("Yaw command 0 (open loop: the policy's own heading drift)." if not hold else
            f"**Heading hold on**: yaw-rate command = {hold:g}/s x heading error (capped at "
            "0.5 rad/s), from the simulated base heading, as a joystick's heading mode; the "
            "open-loop drift is in a report without it.")
    return ["## Gait vs the human reference (`gait`)", "", mode, "",
            "Policy at each clip's own measured speed (mean over its envs, 8 s window after the "
            "ramp and 2 s of settling) beside the retargeted clip, both by the same kinematic "
            "contact rule; `duty_force` and `flight_force` (policy only) use the sole contact "
            "sensors instead (> 20 N): a kinematic 'flight' with force contact is a sliding "
            "foot. `slip_m_s` is the sole site's speed in stance (by third of the stance: "
            "`slip_early/mid/late`); `contact_slip_m_s` (policy only, from the physics) the "
            "speed of the foot's material points at its MuJoCo contacts, which a foot rolling "
            "over its toe edge at push-off does not have. `trunk_pitch_deg` is the base "
            "(pelvis) pitch, positive leaning forward.",
            "", md_table(side), "",
            "Walking targets on the walk clips (policy / reference; step frequency and stride "
            "within 30 %, clearance >= 5 cm, slip <= 5 cm/s, duty within 0.15, heading drift "
            "<= 0.5 deg/s, joint limits):", "",
            _targets_text(t), "",
            "W-1 between policy and reference style features (single frames, normalised by "
            "the reference's mean and std, exact EMD on up to 1000 vs 1000 frames, 5 repeats; "
            "`floor_mean`: the same between the two time halves of the reference):", "",
            w1_text, "", *_joint_gap_text(res.get("joint_gaps")), "![gait](gait.png)", ""] + [
            f"![{f}]({f})" for f in res.get("files", []) if f.startswith("gait_frames_")] + [""]


def _targets_text(t: pd.DataFrame) -> str:
    rows = gait_rows(t.to_dict("records"))
    return md_table(pd.DataFrame(rows)) if rows else "(no walk clip in the index)"


def gait_rows(table: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per walk clip of a gait table: policy / reference pairs and the walking targets met."""
    from hmimic.eval.targets import walk_target_checks

    def pair(r: dict[str, Any], key: str, scale: float = 1.0) -> str:
        p, q = (r.get(f"{key}_{w}", float("nan")) for w in ("policy", "ref"))
        p, q = (float("nan") if v is None else v * scale for v in (p, q))
        return f"{p:.3g} / {q:.3g}"
    rows = []
    for r in table:
        if r.get("label") != "walk":
            continue
        checks = walk_target_checks(r)
        rows.append({"clip": r["clip"], "command_m_s": r["command_m_s"],
                     "survived": r["survived"], "steps_hz": pair(r, "step_freq_hz"),
                     "stride_m": pair(r, "stride_m"),
                     "clearance_cm": pair(r, "clearance_m", 100.0),
                     "slip_m_s": pair(r, "slip_m_s"), "duty": pair(r, "duty"),
                     "yaw_deg_s": pair(r, "yaw_rate_deg_s"),
                     "speed_m_s": pair(r, "speed_heading_m_s"),
                     "targets": f"{sum(checks.values())}/{len(checks)}",
                     "missed": ", ".join(k for k, ok in checks.items() if not ok) or "-"})
    return rows


def _summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"gait": {"table": json_records(r["table"]), "w1": json_records(r["w1"]),
                     "joint_gaps": json_records(r["joint_gaps"])}}


def _gait_line(r: dict[str, Any]) -> str:
    f_ref, f_pol = r.get("step_freq_hz_ref") or 0.0, r.get("step_freq_hz_policy") or 0.0
    return (f"- gait on {r['clip']} at {r['command_m_s']:.2f} m/s: {r['gait_policy']} (human: "
            f"{r['gait_ref']}), survived {r['survived']}, step frequency {f_pol:.2f} Hz "
            f"(human {f_ref:.2f})")


PROTOCOL = Protocol("gait", lambda ctx, out, cfg, index: run_gait(
    ctx, out, index, max(2, cfg.envs // 4), cfg.seed, cfg.video,  # type: ignore[arg-type]
    cfg.heading_hold_gain),
    _gait_section, _summary, card=lambda part: [_gait_line(r) for r in part.get("table", [])])
