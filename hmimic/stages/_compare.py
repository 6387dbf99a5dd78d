"""Shared by the stages (not a stage): the loss comparison and ablation table of
`hmimic evaluate --compare RUN ...` (compare.md, compare.json, a figure)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from hmimic.io.artifacts import atomic_path, write_json
from hmimic.stages._checkpoint import config_from, read_run_json
from hmimic.stages._files import save_fig
from hmimic.stages.protocols.common import md_table
from hmimic.stages.protocols.gait import gait_rows as walk_target_rows

LAST_10 = {"critic/d_ref_mean": "D_ref", "critic/d_gen_mean": "D_gen",
           "critic/heldout_accuracy": "heldout_acc",
           "critic/heldout_policy_called_policy": "policy_called_policy",
           "critic/heldout_auc": "heldout_auc",
           "reward/style_reward": "rS_mean",
           "reward/style_reward_std": "rS_std", "reward/vel_lin": "rV_lin",
           "episode_length": "episode_len", "vel_x_abs_err": "vx_err_m_s"}
IGNORED_KEYS = ("torch_threads", "inference_threads", "env.nthread", "checkpoint_every",
                "iterations", "device", "compile")


def _flat(d: dict[str, Any], pre: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        out |= _flat(v, f"{pre}{k}.") if isinstance(v, dict) else {f"{pre}{k}": v}
    return out


def config_changes(cfgs: list[dict[str, Any]]) -> list[str]:
    """Per run, the config fields that differ from the first run (threads and the like
    ignored), as `key=value` text: what an ablation arm changed. Fields that only some runs
    have (configs of different hmimic versions) are left out."""
    flat = [_flat(c) for c in cfgs]
    keys = sorted(set.intersection(*(set(f) for f in flat)))
    out = []
    for f in flat:
        diff = [f"{k}={f.get(k)}" for k in keys if f.get(k) != flat[0].get(k)
                and not k.endswith(IGNORED_KEYS)]
        out.append(", ".join(diff) or "-")
    return out


def training_row(df: pd.DataFrame) -> dict[str, Any]:
    """Fig. 5 numbers (range and last-half std of D and r^S) and the last-10 % means."""
    row: dict[str, Any] = {"samples": int(df["samples"].iloc[-1])}
    half, tail = df.iloc[len(df) // 2:], df.iloc[-max(1, len(df) // 10):]
    for col in ("critic/d_ref_mean", "critic/d_gen_mean", "reward/style_reward"):
        if col in df:
            row[f"{col} range"] = float(df[col].max() - df[col].min())
            row[f"{col} last-half std"] = float(half[col].std())
    row |= {name: float(tail[col].mean()) for col, name in LAST_10.items() if col in df}
    return row


def compare_runs(runs: list[Path], out: Path) -> dict[str, Any]:
    """Paper Fig. 5 and the ablation table: per run, what its config changed against the first
    run, the critic and style-reward numbers over the last 10 % of training, W-1 to the walk
    references and the gait at matched commands (from each run's evaluation, if there is
    one), with the walking targets checked."""
    from hmimic.viz.eval_plots import compare_figure

    dfs: dict[str, pd.DataFrame] = {}
    rows: list[dict[str, Any]] = []
    gait_rows: list[dict[str, Any]] = []
    cfgs: list[dict[str, Any]] = []
    for r in runs:
        df = pd.read_parquet(r / "metrics.parquet")
        cfg = read_run_json(r / "config.json")["config"]
        dfs[r.name] = df
        # resolved in today's schema: a field newer than a run's config shows its default
        cfgs.append(config_from(cfg, r / "config.json").model_dump(mode="json"))
        summary = _evaluation_summary(r)
        rows.append({"run": r.name, "loss": cfgs[-1]["critic"]["loss"]} | training_row(df)
                    | _w1_numbers(summary))
        gait_rows += [{"run": r.name} | g
                      for g in walk_target_rows(summary.get("gait", {}).get("table", []))]
    for row, change in zip(rows, config_changes(cfgs), strict=True):
        row["changes"] = change
    out.mkdir(parents=True, exist_ok=True)
    table, gait = pd.DataFrame(rows), pd.DataFrame(gait_rows)
    fig = save_fig(compare_figure(dfs), out / "compare.png")
    lines = ["# Run comparison", "", "Training numbers: `range` and `last-half std` over the "
             "run (paper Fig. 5), the rest means over its last 10 % of iterations. `changes`: "
             "config fields that differ from the first run.", "", md_table(table), ""]
    if not gait.empty:
        lines += ["## Gait at matched commands (policy / reference)", "",
                  "From each run's `gait` evaluation; `targets` counts the walking targets met "
                  "(step frequency and stride within 30 %, clearance >= 5 cm, slip <= 5 cm/s, "
                  "duty within 0.15, heading drift <= 0.5 deg/s, joint limits).", "",
                  md_table(gait), ""]
    lines += [f"![compare]({fig})", ""]
    with atomic_path(out / "compare.md") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    res = {"table": json.loads(table.to_json(orient="records")),
           "gait": json.loads(gait.to_json(orient="records")), "figure": fig}
    write_json(out / "compare.json", res)
    return res


def _evaluation_summary(run: Path) -> dict[str, Any]:
    """The run's evaluation summary.json (reports/RUN or RUN/evaluation), or {}."""
    for cand in (Path("reports") / run.name / "summary.json", run / "evaluation" /
                 "summary.json"):
        if cand.is_file():
            return dict(json.loads(cand.read_text()))
    return {}


def _w1_numbers(summary: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for r in summary.get("gait", {}).get("w1", []):
        if r["group"] == "all" and r["reference"] == "label:walk":
            out["w1_walk"], out["w1_walk_floor"] = r["w1_mean"], r["floor_mean"]
            out["w1_walk_excess"] = r["w1_mean"] - r["floor_mean"]
    return out
