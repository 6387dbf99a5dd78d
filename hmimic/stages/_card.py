"""The model card of a run folder: MODEL_CARD.md and learning_curve.png, with the full lineage
of warm starts (each source's samples and training time up to the iteration taken over). This
module reads the run's files and writes the card; its Markdown is hmimic.eval.card's."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from hmimic.eval import card as C
from hmimic.io.artifacts import atomic_path, write_json
from hmimic.stages._checkpoint import config_from, read_run_json
from hmimic.stages.protocols import PROTOCOLS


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


def _summaries(run: Path) -> list[tuple[str, dict[str, Any]]]:
    """Every `evaluation/*.json` of the run (`hmimic evaluate` summaries copied there)."""
    d = run / "evaluation"
    return [(f.name, json.loads(f.read_text())) for f in sorted(d.glob("*.json"))] \
        if d.is_dir() else []


def _branches(run: Path) -> list[str]:
    d = run / "history"
    return [b.name for b in sorted(d.glob("*.parquet"))] if d.is_dir() else []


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
    cfg = config_from(saved["config"], run / "config.json").model_dump()
    lineage = C.lineage_table(lineage_rows(run, saved)) if saved.get("init_from") else []
    lines = (C.header_lines(run.name, df, saved, cfg) + C.metric_lines(df) + lineage
             + C.evaluation_lines(_summaries(run), {k: p.card for k, p in PROTOCOLS.items()})
             + C.tail_lines(str(run), saved, _branches(run), notes))
    out = run / "MODEL_CARD.md"
    with atomic_path(out) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return out
