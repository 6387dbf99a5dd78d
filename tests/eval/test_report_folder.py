"""A report folder holds one report: an evaluation over an earlier one removes the earlier
tables it does not rewrite (issue 40: `--protocol turn -o X` over a `stand` report left
stand*.parquet beside the new report), and never touches a folder that is not an evaluation's."""

from __future__ import annotations

import json

from hmimic.stages._files import previous_outputs, remove_stale


def _touch(d, *names):
    for n in names:
        (d / n).parent.mkdir(parents=True, exist_ok=True)
        (d / n).write_text("x")


def test_an_earlier_reports_tables_go(tmp_path) -> None:
    _touch(tmp_path, "stand.parquet", "stand_pushes.parquet", "report.md", "notes.txt")
    (tmp_path / "summary.json").write_text(json.dumps({
        "schema": {"name": "hmimic.evaluation", "version": 1},
        "files": ["stand.parquet", "stand_pushes.parquet", "report.md", "summary.json"]}))
    prev = previous_outputs(tmp_path)
    _touch(tmp_path, "turn.parquet")
    remove_stale(tmp_path, prev, {"turn.parquet", "report.md", "summary.json"})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "report.md",
                                                          "summary.json", "turn.parquet"]


def test_an_older_report_without_a_list_and_a_foreign_folder(tmp_path) -> None:
    old, other = tmp_path / "old", tmp_path / "other"
    _touch(old, "stand.parquet", "stand.png", "keep.csv")
    (old / "summary.json").write_text(json.dumps({"schema": {"name": "hmimic.evaluation"}}))
    remove_stale(old, previous_outputs(old), {"summary.json", "report.md"})
    assert sorted(p.name for p in old.iterdir()) == ["keep.csv", "summary.json"]
    _touch(other, "data.parquet")
    (other / "summary.json").write_text(json.dumps({"something": "else"}))
    assert previous_outputs(other) == []
    assert previous_outputs(tmp_path / "missing") == []
