"""`hmimic card`: a run folder's model card, with the evaluations it was measured by.

A report folder's `summary.json` (what `hmimic evaluate` measured) is copied into the run's
`evaluation/` folder under the report's name, then MODEL_CARD.md and learning_curve.png are
written from the run's metrics, config, lineage and every evaluation there."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from hmimic.errors import DataNotFoundError, InputFileError
from hmimic.io.artifacts import atomic_path
from hmimic.stages._card import write_model_card


def _add_evaluation(run: Path, report: Path) -> Path:
    src = report / "summary.json" if report.is_dir() else report
    if not src.is_file():
        raise DataNotFoundError(f"{report}: no summary.json (an `hmimic evaluate -o` folder)")
    try:
        d = json.loads(src.read_text())
    except json.JSONDecodeError as e:
        raise InputFileError(src, f"not JSON: {e.msg}", e.lineno) from None
    if not isinstance(d, dict) or "meta" not in d:
        raise InputFileError(src, "not an `hmimic evaluate` summary (no 'meta')")
    name = report.name if report.is_dir() else report.stem
    dst = run / "evaluation" / f"summary_{name}.json"
    dst.parent.mkdir(exist_ok=True)
    with atomic_path(dst) as tmp:
        shutil.copyfile(src, tmp)
    return dst


def write_card(run: Path, notes: Path | None = None,
               reports: list[Path] | None = None) -> Path:
    """Copy each report's summary into `run/evaluation/`, then write the run's model card;
    `notes`: a Markdown file for the card's notes section ('{run}' becomes the run's path)."""
    if run.is_file():
        run = run.parent
    for f in ("config.json", "metrics.parquet"):
        if not (run / f).is_file():
            raise DataNotFoundError(f"{run}: no {f} (a `hmimic train -o` folder)")
    if notes is not None and not notes.is_file():
        raise DataNotFoundError(f"{notes}: notes file not found")
    text = notes.read_text().replace("{run}", str(run)) if notes else None
    for rep in reports or []:
        _add_evaluation(run, rep)
    return write_model_card(run, notes=text)
