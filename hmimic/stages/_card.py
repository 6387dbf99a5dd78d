"""The model card of a run folder: MODEL_CARD.md and learning_curve.png, with the full lineage
of warm starts (each source's samples and training time up to the iteration taken over)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from hmimic.io.artifacts import atomic_path, write_json
from hmimic.stages._checkpoint import config_from, read_run_json
from hmimic.stages.protocols import PROTOCOLS


def _robot_line(saved: dict[str, Any]) -> str:
    ins = saved["meta"]["inputs"]
    model = ins.get("robot_model", ins.get("urdf", {})).get("path", "?")
    name = (saved.get("robot") or {}).get("spec", {}).get("name", "JAXON_JVRC")
    return f"{name} (`{model}`)"


def _lineage_lines(saved: dict[str, Any]) -> list[str]:
    w = saved.get("init_from")
    if not w:
        return []
    return [f"- warm start: from `{w['checkpoint']}` (its iteration {w['iteration']}, "
            f"{w['samples']:,} samples; actor remapped: {w['actions_remapped']}); the "
            "counts above start there"]


def lineage_rows(run: Path, saved: dict[str, Any]) -> list[dict[str, Any]]:
    """The chain of warm starts from `run` back to a run from scratch: per run (newest first)
    the iterations, samples and training time (collect + update) it contributed, i.e. up to
    the iteration the next run took over. Sources are read where `init_from` names them; where
    one is not here the chain ends with its recorded counts and `missing: True`."""
    rows: list[dict[str, Any]] = []
    cur, cur_saved, upto = run, saved, None
    for _ in range(64):  # a chain of warm starts, never a cycle
        df = pd.read_parquet(cur / "metrics.parquet",
                             columns=["iteration", "samples", "collect_s", "update_s"])
        if upto is not None:
            df = df[df["iteration"] <= upto]
        rows.append({"run": str(cur), "iterations": int(df["iteration"].iloc[-1]),
                     "samples": int(df["samples"].iloc[-1]),
                     "training_h": float((df["collect_s"] + df["update_s"]).sum()) / 3600})
        w = cur_saved.get("init_from")
        if not w:
            break
        src = Path(w["checkpoint"]).parent
        if not ((src / "config.json").is_file() and (src / "metrics.parquet").is_file()):
            frozen = frozen_lineage(cur, str(src))
            rows += frozen or [{"run": str(src), "iterations": int(w["iteration"]),
                                "samples": int(w["samples"]), "training_h": float("nan"),
                                "missing": True}]
            break
        cur, cur_saved = src, read_run_json(src / "config.json")
        upto = int(w["iteration"])
    return rows


LINEAGE_FILE = "lineage.json"  # a kept model's lineage, frozen before its parents left the tree


def freeze_lineage(run: Path) -> Path:
    """Write RUN/lineage.json: the lineage rows as they read now (hmimic.stages._card.
    lineage_rows), so the run's card and budget still add up once its parents' folders are
    gone."""
    rows = lineage_rows(run, read_run_json(run / "config.json"))
    path = run / LINEAGE_FILE
    write_json(path, {"schema": {"name": "hmimic.lineage", "version": 1}, "rows": rows})
    return path


def frozen_lineage(run: Path, source: str) -> list[dict[str, Any]]:
    """The rows of `run`'s frozen lineage from `source` on (newest first), [] without one."""
    path = run / LINEAGE_FILE
    if not path.is_file():
        return []
    rows = json.loads(path.read_text())["rows"]
    names = [r["run"] for r in rows]
    return [r | {"frozen": True} for r in rows[names.index(source):]] if source in names else []


def _lineage_table(run: Path, saved: dict[str, Any]) -> list[str]:
    if not saved.get("init_from"):
        return []
    rows = lineage_rows(run, saved)
    lines = ["", "## Lineage (warm starts, newest first)", "",
             "| run | iterations | samples | training time [h] |", "|---|---|---|---|"]
    lines += [f"| `{r['run']}`{' (not here: counts as recorded)' if r.get('missing') else ''}"
              f"{' (not here: from the frozen lineage.json)' if r.get('frozen') else ''} "
              f"| {r['iterations']} | {r['samples']:,} | {r['training_h']:.2f} |" for r in rows]
    known_h = sum(r["training_h"] for r in rows if not r.get("missing"))
    more = " + the missing source's" if any(r.get("missing") for r in rows) else ""
    lines.append(f"| total | | {sum(r['samples'] for r in rows):,} | {known_h:.2f}{more} |")
    return lines


def _machine_line() -> str:
    import os
    import platform

    import torch

    gpu = torch.cuda.get_device_name(0) if torch.cuda.is_available() else "no GPU"
    cpu = platform.processor() or platform.machine()
    return f"- machine: {cpu}, {os.cpu_count()} CPU cores, {gpu}"


def _header_lines(run: Path, df: pd.DataFrame, saved: dict[str, Any]) -> list[str]:
    cfg, meta = config_from(saved["config"], run / "config.json").model_dump(), saved["meta"]
    run_c, pol, crit = cfg["runner"], cfg["policy"], cfg["critic"]
    wall = float((df["collect_s"] + df["update_s"]).sum())
    index = meta["inputs"]["index"]
    return [f"# Model card: {run.name}", "",
            f"- loss: `{crit['loss']}`; seed {run_c['seed']}; device {run_c['device']}",
            f"- iterations: {int(df['iteration'].iloc[-1])}; samples: "
            f"{int(df['samples'].iloc[-1]):,}; training wall time: {wall / 3600:.2f} h "
            f"(collect + update, excluding checkpoints)",
            _machine_line(),
            f"- data: `{index['path']}` (sha256 {index['sha256'][:12]}...), robot "
            f"{_robot_line(saved)}",
            f"- networks: actor {pol['actor_hidden']}, critic {pol['critic_hidden']}, motion "
            f"critic {crit['hidden']} (ELU); lr {cfg['ppo']['learning_rate']}"
            + _value_rate(cfg['ppo']),
            f"- hmimic {meta['hmimic_version']} at commit {meta['git_commit']}",
            *_lineage_lines(saved)]


def _value_rate(ppo: dict[str, Any]) -> str:
    """The value function's own fixed rate, where the run set one."""
    v = ppo.get("value_learning_rate")
    return f" (value function: fixed {v})" if v is not None else ""


_CARD_METRICS = ("episode_length", "reward/vel_lin", "reward/vel_yaw", "reward/style_reward",
                 "vel_x_abs_err", "critic/d_ref_mean", "critic/d_gen_mean",
                 "critic/critic_gap", "samples_per_s",
                 "push_level_m_s")  # the mean kick level, logged with a push curriculum only


def _metric_lines(df: pd.DataFrame) -> list[str]:
    last = df.iloc[-20:].mean(numeric_only=True)
    lines = ["", "## Final metrics (mean of the last 20 iterations)", "",
             "| metric | value |", "|---|---|"]
    return lines + [f"| {k} | {last[k]:.4g} |" for k in _CARD_METRICS if k in last]


_NOT_PROTOCOLS = ("meta", "schema", "timing_s", "push_no_step_bound", "files")
#: the protocols' card lines in the order the card lists them
CARD_ORDER = ("stand", "push", "gait", "sim2sim", "sweep", "transitions")


def _evaluation_lines(run: Path) -> list[str]:
    """Every `evaluation/*.json` (an `hmimic evaluate` summary.json copied into the run
    folder), rendered from the simulated physics it measured, with its seed: each protocol's
    own card lines (hmimic.stages.protocols), in CARD_ORDER."""
    files = sorted((run / "evaluation").glob("*.json")) if (run / "evaluation").is_dir() else []
    if not files:
        return []
    lines = ["", "## Evaluation (`hmimic evaluate`, from the simulated physics)"]
    for f in files:
        d = json.loads(f.read_text())
        cfg = d.get("meta", {}).get("config", {})
        lines += ["", f"`evaluation/{f.name}`: seed {cfg.get('seed', '?')}, protocols "
                      f"{', '.join(k for k in d if k not in _NOT_PROTOCOLS)}", ""]
        for name in CARD_ORDER:
            if name in d:
                lines += PROTOCOLS[name].card(d[name])
    return lines


def _tail_lines(run: Path, saved: dict[str, Any], notes: str | None) -> list[str]:
    lines: list[str] = []
    steps = saved.get("resumed_with", [])
    if steps:
        lines += ["", "## Curriculum steps (`--resume --set`, in order)", ""]
        lines += [f"{i}. `{json.dumps(step)}`" for i, step in enumerate(steps, 1)]
    branches = sorted((run / "history").glob("*.parquet")) if (run / "history").is_dir() else []
    if branches:
        lines += ["", "Abandoned branches (their metrics, for the record): " +
                  ", ".join(f"`history/{b.name}`" for b in branches)]
    if notes:
        lines += ["", "## Notes", "", notes.strip()]
    return lines + ["", "![learning curve](learning_curve.png)", "",
                    "Full configuration: `config.json`. Resume: `hmimic train --resume -o "
                    f"{run}`."]


def write_model_card(run: Path, notes: str | None = None) -> Path:
    """MODEL_CARD.md and learning_curve.png for a run folder; its `evaluation/*.json`
    summaries, where there are any, are rendered in an evaluation section."""
    import matplotlib.pyplot as plt

    from hmimic.viz.curves import learning_curves

    df = pd.read_parquet(run / "metrics.parquet")
    saved = read_run_json(run / "config.json")
    loss = config_from(saved["config"], run / "config.json").critic.loss
    fig = learning_curves(df, f"{run.name}: loss {loss}")
    with atomic_path(run / "learning_curve.png", keep_suffix=True) as tmp:
        fig.savefig(tmp, dpi=90)
    plt.close(fig)
    lines = (_header_lines(run, df, saved) + _metric_lines(df) + _lineage_table(run, saved)
             + _evaluation_lines(run) + _tail_lines(run, saved, notes))
    out = run / "MODEL_CARD.md"
    with atomic_path(out) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return out
