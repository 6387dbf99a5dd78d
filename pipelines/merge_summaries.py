"""One canonical evaluation/summary.json from several `hmimic evaluate` runs of one model (the
all-gaits report runs three, each with its own --envs): their protocols' tables side by side,
the first run's meta, and a note naming the parts. The parts are copied beside it as
summary_<name>.json (name: the report folder's).

    .venv/bin/python pipelines/merge_summaries.py models/jaxon-all-gaits/evaluation \\
        reports/all-gaits-12345/{sweep,gait,sim2sim}
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

SKIP = {"meta", "schema", "timing_s", "files"}


def merge(out: Path, reports: list[Path]) -> Path:
    merged: dict = {}
    names = []
    for r in reports:
        s = json.loads((r / "summary.json").read_text())
        if not merged:
            merged = {"meta": s["meta"], "schema": s["schema"]}
        merged |= {k: v for k, v in s.items() if k not in SKIP}
        names.append(f"summary_{r.name}.json")
        shutil.copy(r / "summary.json", out / names[-1])
    seeds = sorted({json.loads((r / "summary.json").read_text())["meta"]["config"]["seed"]
                    for r in reports})
    merged["note"] = (f"{', '.join(names)} merged ({len(reports)} hmimic evaluate runs, seed "
                      f"{', '.join(map(str, seeds))})")
    tmp = out / ".summary.json.tmp"
    tmp.write_text(json.dumps(merged, indent=1) + "\n")
    tmp.replace(out / "summary.json")
    return out / "summary.json"


if __name__ == "__main__":
    dest = Path(sys.argv[1])
    dest.mkdir(parents=True, exist_ok=True)
    print(merge(dest, [Path(p) for p in sys.argv[2:]]))
