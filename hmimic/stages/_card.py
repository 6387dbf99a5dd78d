"""The model card of a run folder: MODEL_CARD.md and learning_curve.png, with the full lineage
of warm starts (each source's samples and training time up to the iteration taken over)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from hmimic.io.artifacts import atomic_path, write_json
from hmimic.stages._checkpoint import config_from, read_run_json
from hmimic.stages.protocols.common import bound_split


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


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def _stand_lines(stand: dict[str, Any]) -> list[str]:
    p, bound = stand["pushes"], stand.get("no_step_bound", {})
    b = bound.get("bound_m_s", {})
    ci = stand.get("survival_ci95")  # summaries before the interval was recorded lack it
    ci_s = f" (95 % interval {_pct(ci[0])} to {_pct(ci[1])})" if ci else ""
    out = [f"- stand: {_pct(stand['survival'])}{ci_s} of {stand['episodes']} episodes of "
           f"{stand['seconds']:g} s survived under random pushes (every {p['interval_s'][0]:g}-"
           f"{p['interval_s'][1]:g} s, up to {p['max_per_axis_m_s']:g} m/s per horizontal axis)"]
    if b:
        out[0] += (f"; no-step bound back / forward / sideways {b['back']:.2f} / "
                   f"{b['forward']:.2f} / {b['left']:.2f} m/s")
    if "falls_by_bound" in stand:
        out.append("- stand, falls after a kick: " + bound_split(stand["falls_by_bound"]))
    return out


def _push_lines(push: dict[str, Any]) -> list[str]:
    out = []
    for cmd, rows in push.items():
        if not isinstance(rows, list) or not rows or "survival" not in rows[0]:
            continue
        low = [r for r in rows if r["magnitude_m_s"] <= 0.5 + 1e-9]
        bad = [r for r in low if r["survival"] < 0.95]
        out.append(f"- push matrix ({cmd}): {len(bad)} of {len(low)} cells up to 0.5 m/s "
                   f"below 95 % survival; a step in some episode of "
                   f"{_pct(sum(r['stepped'] > 0 for r in rows) / len(rows))} of its cells")
    return out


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


def _gait_line(r: dict[str, Any]) -> str:
    f_ref, f_pol = r.get("step_freq_hz_ref") or 0.0, r.get("step_freq_hz_policy") or 0.0
    return (f"- gait on {r['clip']} at {r['command_m_s']:.2f} m/s: {r['gait_policy']} (human: "
            f"{r['gait_ref']}), survived {r['survived']}, step frequency {f_pol:.2f} Hz "
            f"(human {f_ref:.2f})")


def _sim2sim_lines(s2s: dict[str, Any]) -> list[str]:
    rows = s2s.get("table", [])
    ok = [r for r in rows if r["survival"] >= 1.0 and r["tracking_error_m_s"] <= 0.2]
    return [f"- sim2sim: {len(ok)} of {len(rows)} setups pass (survival 1.0, tracking error "
            "<= 0.2 m/s); failing: " + (", ".join(r["setup"] for r in rows if r not in ok)
                                         or "none")] if rows else []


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


def _evaluation_lines(run: Path) -> list[str]:
    """Every `evaluation/*.json` (an `hmimic evaluate` summary.json copied into the run
    folder), rendered from the simulated physics it measured, with its seed."""
    files = sorted((run / "evaluation").glob("*.json")) if (run / "evaluation").is_dir() else []
    if not files:
        return []
    lines = ["", "## Evaluation (`hmimic evaluate`, from the simulated physics)"]
    for f in files:
        d = json.loads(f.read_text())
        cfg = d.get("meta", {}).get("config", {})
        lines += ["", f"`evaluation/{f.name}`: seed {cfg.get('seed', '?')}, protocols "
                      f"{', '.join(k for k in d if k not in _NOT_PROTOCOLS)}", ""]
        lines += _stand_lines(d["stand"]) if "stand" in d else []
        lines += _push_lines(d["push"]) if "push" in d else []
        lines += [_gait_line(r) for r in d.get("gait", {}).get("table", [])]
        lines += _sim2sim_lines(d["sim2sim"]) if "sim2sim" in d else []
        lines += _sweep_lines(d["sweep"]) if "sweep" in d else []
        lines += _transitions_lines(d["transitions"]) if "transitions" in d else []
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
