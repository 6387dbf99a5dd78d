"""A model card's Markdown (hmimic.stages._card reads the run folder and writes the file):
its header, final metrics, lineage table, evaluation section and notes, each built from
what the run's files hold (config, metrics, lineage rows, evaluation summaries), never from
the files themselves."""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from typing import Any

import pandas as pd

CardFn = Callable[[dict[str, Any]], list[str]]  # a protocol's card lines from its summary


def robot_line(saved: dict[str, Any]) -> str:
    ins = saved["meta"]["inputs"]
    model = ins.get("robot_model", ins.get("urdf", {})).get("path", "?")
    name = (saved.get("robot") or {}).get("spec", {}).get("name", "JAXON_JVRC")
    return f"{name} (`{model}`)"


def lineage_lines(saved: dict[str, Any]) -> list[str]:
    w = saved.get("init_from")
    if not w:
        return []
    return [f"- warm start: from `{w['checkpoint']}` (its iteration {w['iteration']}, "
            f"{w['samples']:,} samples; actor remapped: {w['actions_remapped']}); the "
            "counts above start there"]


def lineage_table(rows: list[dict[str, Any]]) -> list[str]:
    """The lineage rows (hmimic.stages._card.lineage_rows, newest first) as a table."""
    lines = ["", "## Lineage (warm starts, newest first)", "",
             "| run | iterations | samples | training time [h] |", "|---|---|---|---|"]
    lines += [f"| `{r['run']}`{' (not here: counts as recorded)' if r.get('missing') else ''}"
              f"{' (not here: from the frozen lineage.json)' if r.get('frozen') else ''} "
              f"| {r['iterations']} | {r['samples']:,} | {r['training_h']:.2f} |" for r in rows]
    known_h = sum(r["training_h"] for r in rows if not r.get("missing"))
    more = " + the missing source's" if any(r.get("missing") for r in rows) else ""
    lines.append(f"| total | | {sum(r['samples'] for r in rows):,} | {known_h:.2f}{more} |")
    return lines


def machine_line() -> str:
    import os
    import platform

    import torch

    gpu = torch.cuda.get_device_name(0) if torch.cuda.is_available() else "no GPU"
    cpu = platform.processor() or platform.machine()
    return f"- machine: {cpu}, {os.cpu_count()} CPU cores, {gpu}"


def header_lines(name: str, df: pd.DataFrame, saved: dict[str, Any],
                 cfg: dict[str, Any]) -> list[str]:
    """Title, loss, counts, machine, data, networks, version; `cfg`: the run's resolved
    training config as a mapping."""
    meta = saved["meta"]
    run_c, pol, crit = cfg["runner"], cfg["policy"], cfg["critic"]
    wall = float((df["collect_s"] + df["update_s"]).sum())
    index = meta["inputs"]["index"]
    return [f"# Model card: {name}", "",
            f"- loss: `{crit['loss']}`; seed {run_c['seed']}; device {run_c['device']}",
            f"- iterations: {int(df['iteration'].iloc[-1])}; samples: "
            f"{int(df['samples'].iloc[-1]):,}; training wall time: {wall / 3600:.2f} h "
            f"(collect + update, excluding checkpoints)",
            machine_line(),
            f"- data: `{index['path']}` (sha256 {index['sha256'][:12]}...), robot "
            f"{robot_line(saved)}",
            f"- networks: actor {pol['actor_hidden']}, critic {pol['critic_hidden']}, motion "
            f"critic {crit['hidden']} (ELU); lr {cfg['ppo']['learning_rate']}"
            + value_rate(cfg['ppo']),
            f"- hmimic {meta['hmimic_version']} at commit {meta['git_commit']}",
            *lineage_lines(saved)]


def value_rate(ppo: dict[str, Any]) -> str:
    """The value function's own fixed rate, where the run set one."""
    v = ppo.get("value_learning_rate")
    return f" (value function: fixed {v})" if v is not None else ""


CARD_METRICS = ("episode_length", "reward/vel_lin", "reward/vel_yaw", "reward/style_reward",
                 "vel_x_abs_err", "critic/d_ref_mean", "critic/d_gen_mean",
                 "critic/critic_gap", "samples_per_s",
                 "push_level_m_s")  # the mean kick level, logged with a push curriculum only


def metric_lines(df: pd.DataFrame) -> list[str]:
    last = df.iloc[-20:].mean(numeric_only=True)
    lines = ["", "## Final metrics (mean of the last 20 iterations)", "",
             "| metric | value |", "|---|---|"]
    return lines + [f"| {k} | {last[k]:.4g} |" for k in CARD_METRICS if k in last]


NOT_PROTOCOLS = ("meta", "schema", "timing_s", "push_no_step_bound", "files")
#: the protocols' card lines in the order the card lists them
CARD_ORDER = ("stand", "push", "gait", "sim2sim", "sweep", "transitions")


def evaluation_lines(summaries: list[tuple[str, dict[str, Any]]],
                     cards: Mapping[str, CardFn]) -> list[str]:
    """The evaluation section from (file name, `hmimic evaluate` summary) pairs, rendered
    from the simulated physics they measured, with their seeds: each protocol's own card
    lines (`cards`: the protocols' `card`), in CARD_ORDER."""
    if not summaries:
        return []
    lines = ["", "## Evaluation (`hmimic evaluate`, from the simulated physics)"]
    for fname, d in summaries:
        cfg = d.get("meta", {}).get("config", {})
        lines += ["", f"`evaluation/{fname}`: seed {cfg.get('seed', '?')}, protocols "
                      f"{', '.join(k for k in d if k not in NOT_PROTOCOLS)}", ""]
        for name in CARD_ORDER:
            if name in d:
                lines += cards[name](d[name])
    return lines


def tail_lines(run: str, saved: dict[str, Any], branches: list[str],
               notes: str | None) -> list[str]:
    """Curriculum steps, abandoned branches (`history/*.parquet` names), notes, the curve and
    the resume command."""
    lines: list[str] = []
    steps = saved.get("resumed_with", [])
    if steps:
        lines += ["", "## Curriculum steps (`--resume --set`, in order)", ""]
        lines += [f"{i}. `{json.dumps(step)}`" for i, step in enumerate(steps, 1)]
    if branches:
        lines += ["", "Abandoned branches (their metrics, for the record): " +
                  ", ".join(f"`history/{b}`" for b in branches)]
    if notes:
        lines += ["", "## Notes", "", notes.strip()]
    return lines + ["", "![learning curve](learning_curve.png)", "",
                    "Full configuration: `config.json`. Resume: `hmimic train --resume -o "
                    f"{run}`."]
