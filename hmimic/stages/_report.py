"""Shared by the stages (not a stage): report.md of an evaluation folder and the loss comparison
(`hmimic evaluate --compare`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.io.artifacts import atomic_path, write_json
from hmimic.stages._files import save_fig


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
              "step_freq_hz_r", "stride_m", "duty", "double_support", "flight", "duty_force",
              "flight_force", "clearance_m",
              "slip_m_s", "base_height_m", "trunk_pitch_deg"]
GAIT_KEYS = ["step_freq_hz", "stride_m", "duty", "double_support", "flight", "duty_force",
             "flight_force", "clearance_m",
             "slip_m_s", "speed_heading_m_s", "yaw_rate_deg_s", "base_height_m",
             "trunk_pitch_deg", "amplitude_rad_LARM", "amplitude_rad_LLEG", "amplitude_rad_CHEST",
             "near_limit_max", "joints_near_limit_over_20pct"]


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
    return ["## Gait vs the human reference (`gait`)", "",
            "Policy at each clip's own measured speed (mean over its envs, 8 s window after the "
            "ramp and 2 s of settling) beside the retargeted clip, both by the same kinematic "
            "contact rule; `duty_force` and `flight_force` (policy only) use the sole contact "
            "sensors instead (> 20 N): a kinematic 'flight' with force contact is a sliding "
            "foot. `trunk_pitch_deg` is the base (pelvis) pitch, positive leaning forward.",
            "", md_table(side), "",
            "W-1 between policy and reference style features (single frames, normalised by "
            "the reference's mean and std, exact EMD on up to 1000 vs 1000 frames, 5 repeats; "
            "`floor_mean`: the same between the two time halves of the reference):", "",
            w1_text, "", "![gait](gait.png)", ""] + [
            f"![{f}]({f})" for f in res.get("files", []) if f.startswith("gait_frames_")] + [""]


def _push_section(res: dict[str, Any]) -> list[str]:
    out = ["## Push recovery (`push`)", "",
           f"One velocity kick at t = 3 s per episode, relative to the robot's heading, "
           f"{res['reps']} episodes per cell; survival = no fall in the 5 s after.", ""]
    for name, t in res["tables"].items():
        piv = t.pivot(index="direction", columns="magnitude_m_s", values="survival")
        piv = piv.loc[[d for d in t["direction"].unique()]]  # the protocol's order
        piv.columns = [f"{c:.1f}" for c in piv.columns]
        out += [f"### {name}", "", md_table(piv.reset_index(), digits=2), "",
                f"![push {name}](push_{name}.png)", ""]
    return out


def write_report(out: Path, run_name: str, results: dict[str, Any], summary: dict[str, Any],
                 cfg: Any) -> Path:
    meta = summary["meta"]
    lines = [f"# Evaluation of `{run_name}`", "",
             f"hmimic {meta['hmimic_version']} at commit {meta['git_commit']}; seed "
             f"{meta['config']['seed']}; deterministic actions. Every number below comes from "
             "the simulated physics (body positions, contact sensors), not from the policy's "
             "outputs. Environment 0 of each batch has the nominal physics, the others draw "
             "theirs from the training randomisation ranges. Contact rule: "
             f"`{json.dumps(meta['config']['contact_rule'])}`.", ""]
    if "sweep" in results:
        r = results["sweep"]
        lines += ["## Velocity sweep (`sweep`, paper Fig. 4)", "",
                  f"Forward command 0 -> {r['v_max']:g} m/s at 0.1 m/s^2 after 2 s of standing, "
                  "zero lateral and yaw command. Per 0.25 m/s command bin (mean over the "
                  "environments alive in it); `duty`/`flight` by the kinematic contact rule, "
                  "`duty_force`/`flight_force` by the sole force sensors (> 20 N); "
                  "`trunk_pitch_deg` is the base (pelvis) pitch, positive forward:", "",
                  md_table(r["table"], SWEEP_COLS), "",
                  f"Detected gait transitions: {r['transitions'] or 'none'}", "",
                  "![sweep](sweep.png)", ""]
    if "gait" in results:
        lines += _gait_section(results["gait"])
    if "push" in results:
        lines += _push_section(results["push"])
    if "stairs" in results:
        lines += ["## Blind stairs (`stairs`)", "",
                  "Six steps up (0.3 m deep), a 0.6 m landing, six down, at a 0.5 m/s command; "
                  "success = past the last step without falling. Base height in the style "
                  "feature and the fall check = height above the ground under the base.", "",
                  md_table(results["stairs"]["table"]), ""]
    if "sim2sim" in results:
        r = results["sim2sim"]
        lines += ["## Sim-to-sim (`sim2sim`)", "",
                  "`hmimic deploy`'s standalone runner (ONNX + policy.json + the MJCF; nothing "
                  "from the training env), 10 s episodes at 0, 0.5 and 1.0 m/s, one change "
                  "from the training physics per row; a fall is the base below "
                  f"{r.get('fall_height_m', 0.5):g} m (the robot's).", "",
                  md_table(r["table"]), "",
                  f"Training randomisation (for comparison): `{json.dumps(r['randomization'])}`",
                  ""]
    figs = [f for p in results.values() for f in p.get("files", []) if f.endswith(".mp4")]
    if figs:
        lines += ["## Videos", ""] + [f"- [{f}]({f})" for f in figs] + [""]
    path = out / "report.md"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return path


def compare_runs(runs: list[Path], out: Path) -> dict[str, Any]:
    """Paper Fig. 5: critic output and style reward of runs that differ in --loss."""
    from hmimic.viz.eval_plots import compare_figure

    dfs, rows = {}, []
    for r in runs:
        df = pd.read_parquet(r / "metrics.parquet")
        cfg = json.loads((r / "config.json").read_text())["config"]
        dfs[r.name] = df
        half = df.iloc[len(df) // 2:]
        row: dict[str, Any] = {"run": r.name, "loss": cfg["loss"], "samples": int(df["samples"].
                                                                                 iloc[-1])}
        for col in ("critic/d_ref_mean", "critic/d_gen_mean", "reward/style_reward"):
            if col in df:
                row[f"{col} range"] = float(df[col].max() - df[col].min())
                row[f"{col} last-half std"] = float(half[col].std())
                row[f"{col} final"] = float(df[col].iloc[-20:].mean())
        rows.append(row | _evaluation_numbers(r))
    out.mkdir(parents=True, exist_ok=True)
    table = pd.DataFrame(rows)
    fig = save_fig(compare_figure(dfs), out / "compare.png")
    lines = ["# Loss comparison", "", md_table(table), "", f"![compare]({fig})", ""]
    with atomic_path(out / "compare.md") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    res = {"table": json.loads(table.to_json(orient="records")), "figure": fig}
    write_json(out / "compare.json", res)
    return res


def _evaluation_numbers(run: Path) -> dict[str, Any]:
    """W-1 and gait numbers from the run's report folder, when `evaluate` has been run."""
    for cand in (Path("reports") / run.name / "summary.json", run / "evaluation" /
                 "summary.json"):
        if cand.is_file():
            s = json.loads(cand.read_text())
            out: dict[str, Any] = {}
            for r in s.get("gait", {}).get("w1", []):
                if r["group"] == "all" and r["reference"] == "label:walk":
                    out["w1_walk"], out["w1_walk_floor"] = r["w1_mean"], r["floor_mean"]
            return out
    return {}
