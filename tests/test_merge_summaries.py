"""pipelines/merge_summaries.py: one canonical summary.json from a report's evaluate runs."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _merge():
    spec = importlib.util.spec_from_file_location("merge", ROOT / "pipelines/merge_summaries.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.merge


def test_protocols_side_by_side_the_first_runs_meta_and_the_parts_copied(tmp_path):
    parts = []
    for name, key, seed in (("sweep", "transitions", 12345), ("gait", "gait", 12345)):
        d = tmp_path / "reports" / name
        d.mkdir(parents=True)
        (d / "summary.json").write_text(json.dumps({
            "meta": {"config": {"seed": seed}, "git_commit": name}, "schema": {"version": 1},
            "timing_s": {key: 1.0}, "files": ["x"], key: {"table": [name]}}))
        parts.append(d)
    out = tmp_path / "evaluation"
    out.mkdir()
    s = json.loads(_merge()(out, parts).read_text())
    assert s["transitions"] == {"table": ["sweep"]} and s["gait"] == {"table": ["gait"]}
    assert s["meta"]["git_commit"] == "sweep" and "timing_s" not in s and "files" not in s
    assert "summary_sweep.json, summary_gait.json merged (2 hmimic evaluate runs, seed " \
           "12345)" == s["note"]
    assert (out / "summary_gait.json").is_file() and not list(out.glob(".*tmp"))
