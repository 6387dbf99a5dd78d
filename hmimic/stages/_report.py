"""Shared by the stages (not a stage): report.md of an evaluation folder (the loss comparison,
`hmimic evaluate --compare`, is hmimic.stages._compare)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.io.artifacts import atomic_path
from hmimic.stages._transitions import sim2sim_sweep_section, transitions_section


def md_table(df: pd.DataFrame, cols: list[str] | None = None, digits: int = 3) -> str:
    cols = [c for c in (cols or list(df.columns)) if c in df.columns]

    def fmt(v: Any) -> str:
        if isinstance(v, float | np.floating):
            return "nan" if not np.isfinite(v) else f"{v:.{digits}g}"
        return str(v)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(fmt(r[c]) for c in cols) + " |" for _, r in df.iterrows()]
    return "\n".join(lines)


SWEEP_COLS = ["bin_m_s", "envs_alive", "falls", "gait", "command_m_s", "tracking_error_m_s",
              "speed_heading_m_s", "speed_world_x_m_s", "yaw_rate_deg_s", "step_freq_hz_l",
              "step_freq_hz_r", "stride_m", "duty", "double_support", "flight", "flight_kin",
              "clearance_m", "slip_m_s", "peak_force_bw", "cost_of_transport", "base_height_m",
              "trunk_pitch_deg"]
GAIT_KEYS = ["step_freq_hz", "stride_m", "duty", "double_support", "flight", "duty_force",
             "flight_force", "clearance_m",
             "slip_m_s", "slip_early_m_s", "slip_mid_m_s", "slip_late_m_s", "contact_slip_m_s",
             "contact_slip_late_m_s", "speed_heading_m_s", "yaw_rate_deg_s", "yaw_sway_deg",
             "step_time_asym", "step_length_asym", "base_height_m", "trunk_pitch_deg",
             "amplitude_rad_LARM", "amplitude_rad_RARM", "amplitude_rad_LLEG",
             "amplitude_rad_CHEST", "near_limit_max", "joints_near_limit_over_20pct"]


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
            out += _no_step_line(res["no_step"])
    return out


def _no_step_line(ns: dict[str, Any]) -> list[str]:
    """The LIP bound (hmimic.eval.capture) beside a standing push table."""
    cells = ", ".join(f"{d} {v:.2f}" for d, v in ns["bound_m_s"].items())
    return [f"Without a step (the linear inverted pendulum's capture point inside the stand "
            f"pose's support polygon, CoM {ns['com_height_m']:.2f} m high) a push is "
            f"recoverable up to [m/s]: {cells}; a hip strategy stretches this a little, past "
            f"it the robot must step.", ""]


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


def _turn_section(r: dict[str, Any]) -> list[str]:
    return ["## Yaw-rate tracking (`turn`)", "",
            "From 2 s of standing: forward speed ramped at 0.5 m/s^2, yaw rate stepped; "
            "the base's world yaw rate over the last 6 s. Fit per speed: measured = gain "
            "x commanded + bias (gain 1, bias 0: perfect).", "",
            md_table(r["table"]), "", md_table(pd.DataFrame(r["fit"])), "",
            "![turn](turn.png)", ""]


def bound_split(fb: dict[str, Any]) -> str:
    """'k of n (x %) within the no-step bound, k of n (y %) beyond it' (falls_by_bound)."""
    def side(d: dict[str, float]) -> str:
        rate = f"{d['fall_rate']:.0%}" if d["pushes"] else "-"
        return f"{d['falls']} of {d['pushes']} kicks ({rate})"
    out = f"{side(fb['within'])} within the no-step bound, {side(fb['beyond'])} beyond it"
    if "stepped" in fb["beyond"]:
        b = fb["beyond"]
        out += f"; {b['stepped']} of the kicks beyond it answered by a step"
    return out


def _bound_bins(bins: list[dict[str, Any]]) -> pd.DataFrame:
    """falls_by_bound's bins as a table: kick / bound range, kicks, falls, fall rate, and
    (where counted) the kicks answered by a step and the falls among them."""
    rows = []
    for b in bins:
        row = {"kick / no-step bound": (f"{b['share_from']:g}-{b['share_to']:g}"
                                        if b["share_to"] is not None
                                        else f"> {b['share_from']:g}"),
               "kicks": b["pushes"], "falls": b["falls"],
               "fall rate": "-" if b["fall_rate"] is None else f"{b['fall_rate']:.0%}"}
        if "stepped" in b:
            row |= {"stepped": b["stepped"], "falls after a step": b["stepped_falls"]}
        rows.append(row)
    return pd.DataFrame(rows)


def _ci(r: dict[str, Any]) -> str:
    lo, hi = r["survival_ci95"]
    return f"{lo:.0%}-{hi:.0%}"


def _stand_section(r: dict[str, Any]) -> list[str]:
    t = r["table"]
    fell = t.dropna(subset=["fell_s"])
    (lo, hi), v = r["pushes"]["interval_s"], r["pushes"]["max_per_axis_m_s"]
    out = ["## Standing under pushes (`stand`)", "",
           f"{r['episodes']} episodes of {r['seconds']:g} s from the stand pose, zero command, "
           f"a random kick every {lo:g}-{hi:g} s of up to {v:g} m/s per horizontal axis "
           "(environment 0 nominal physics, the others randomised); survival = no fall.", "",
           f"**Survival: {r['survival']:.0%}** ({len(t) - len(fell)} of {len(t)}; 95 % Wilson "
           f"interval {_ci(r)}); pushes per "
           f"episode {t['pushes'].mean():.1f}; it stepped in {int((t['steps'] > 0).sum())} of "
           f"{len(t)} episodes ({t['steps'].mean():.1f} steps per episode)."]
    if "no_step" in r:
        share = r["no_step"]["standard_push_share"]
        out += ["", f"{share:.0%} of these pushes stay within the no-step bound (below): a "
                f"robot that never steps survives about {share ** 2:.0%} of episodes with two "
                f"pushes and {share ** 3:.0%} with three.", "", *_no_step_line(r["no_step"])]
    if "by_bound" in r:
        out += ["", "Falls before the next kick: " + bound_split(r["by_bound"]) + " (the "
                "kick's direction taken in the base's heading at the kick). By the kick's "
                "size as a share of the bound along its direction:", "",
                md_table(_bound_bins(r["by_bound"]["bins"]))]
    if len(fell):
        out += ["", "Falls: " + ", ".join(
            f"{a:.1f} s ({b:.1f} s after a push)" if np.isfinite(b) else f"{a:.1f} s (no push)"
            for a, b in zip(fell["fell_s"], fell["since_push_s"], strict=True))]
    return out + [""]


def _stairs_section(r: dict[str, Any]) -> list[str]:
    return ["## Blind stairs (`stairs`)", "",
            "Six steps up (0.3 m deep), a 0.6 m landing, six down, at a 0.5 m/s command; "
            "success = past the last step without falling. Base height in the style "
            "feature and the fall check = height above the ground under the base.", "",
            md_table(r["table"]), ""]


def _sim2sim_section(r: dict[str, Any]) -> list[str]:
    return ["## Sim-to-sim (`sim2sim`)", "",
            "`hmimic deploy`'s standalone runner (ONNX + policy.json + the MJCF; nothing "
            "from the training env), 10 s episodes at 0, 0.5 and 1.0 m/s, one change "
            "from the training physics per row; a fall is the base below "
            f"{r.get('fall_height_m', 0.5):g} m (the robot's).", "",
            md_table(r["table"]), "",
            f"Training randomisation (for comparison): `{json.dumps(r['randomization'])}`", ""]


SECTIONS = {"sweep": _sweep_section, "gait": _gait_section, "turn": _turn_section,
            "push": _push_section, "stand": _stand_section, "stairs": _stairs_section,
            "sim2sim": _sim2sim_section,
            "transitions": lambda r: transitions_section(r, md_table),
            "sim2sim_sweep": lambda r: sim2sim_sweep_section(r, md_table)}


def randomisation_note(cfg: Any) -> str:
    """Which physics the evaluation's environments run: environment 0 the nominal, the others
    a draw from the config's randomisation ranges, which the run trained under or not."""
    trained = bool(getattr(getattr(cfg, "env", None), "randomization", None)
                   and cfg.env.randomization.enabled)
    return ("Environment 0 of each batch has the nominal physics, the others draw theirs from "
            "the randomisation ranges the run trained under." if trained else
            "Environment 0 of each batch has the nominal physics, the others draw theirs from "
            "the config's randomisation ranges, which this run did not train under "
            "(env.randomization.enabled false).")


def write_report(out: Path, run_name: str, results: dict[str, Any], summary: dict[str, Any],
                 cfg: Any) -> Path:
    """report.md: a header, then one section per protocol run (in SECTIONS' order), videos."""
    meta = summary["meta"]
    lines = [f"# Evaluation of `{run_name}`", "",
             f"hmimic {meta['hmimic_version']} at commit {meta['git_commit']}; seed "
             f"{meta['config']['seed']}; deterministic actions. Every number below comes from "
             "the simulated physics (body positions, contact sensors), not from the policy's "
             f"outputs. {randomisation_note(cfg)} Contact rule: "
             f"`{json.dumps(meta['config']['contact_rule'])}`.", ""]
    for name, section in SECTIONS.items():
        if name in results:
            lines += section(results[name])
    figs = [f for p in results.values() for f in p.get("files", []) if f.endswith(".mp4")]
    if figs:
        lines += ["## Videos", ""] + [f"- [{f}]({f})" for f in figs] + [""]
    path = out / "report.md"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return path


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
