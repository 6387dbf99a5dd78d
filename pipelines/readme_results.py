"""Rewrite the README's results table from each kept model's evaluation/summary.json.

    .venv/bin/python pipelines/readme_results.py      (make readme)

tests/test_readme_results.py fails while the README and the summaries disagree."""

from __future__ import annotations

from pathlib import Path

from hmimic.stages.results import rewrite_readme

ROOT = Path(__file__).resolve().parents[1]

if __name__ == "__main__":
    changed = rewrite_readme(ROOT / "README.md", ROOT / "models")
    print("README.md results table " + ("rewritten" if changed else "already current"))
