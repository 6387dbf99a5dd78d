"""Checkpoint selection for issue 39 on the selection seed (777), never the report seed:

    python pipelines/select_candidates.py reports/select-777/CAND ...

Each folder holds `hmimic evaluate CAND --protocol transitions --max 3.5 --envs 8 --seed 777`.
Two measures: the sweep-up bins from 0.25 to 3.0 m/s whose 8-environment mean speed along the
heading is within 0.3 m/s of the bin's mean command (the issue's tracking target, counted only
while every environment is alive), and the step sequences' survivors (0-1-3-1-0 and 0-2-0, of
64). The rule (v2, declared in docs/experiments.md, stop 47, before that stop's candidates
were evaluated): score = bins tracked / 11 + survivors / 64, ties broken by the highest bin
any environment reached alive. `--rule v1`: stops 44-46's lexicographic order (bins tracked,
then survivors, then the top bin). Prints the table and the choice.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def score(folder: Path) -> dict:
    t = json.loads((folder / "summary.json").read_text())["transitions"]
    seed = json.loads((folder / "summary.json").read_text())["meta"]["config"]["seed"]
    up = [r for r in t["table"] if r["phase"] == "up"]
    lo = [float(r["bin_m_s"].split("-")[0]) for r in up]
    tracked = [r for r, b in zip(up, lo, strict=True) if 0.25 <= b < 3.0 and r["envs_alive"] == 8
               and r["tracking_error_m_s"] is not None and r["tracking_error_m_s"] <= 0.3]
    alive = [b for r, b in zip(up, lo, strict=True) if r["envs_alive"]]
    steps = sum(s["survived"] for s in t["steps"])
    return {"candidate": folder.name, "seed": seed, "bins_tracked": len(tracked),
            "step_survivors": steps, "top_bin_alive": max(alive) if alive else None,
            "score": len(tracked) / 11 + steps / 64}


def order(rule: str):
    if rule == "v1":
        return lambda r: (r["bins_tracked"], r["step_survivors"], r["top_bin_alive"] or 0)
    return lambda r: (round(r["score"], 9), r["top_bin_alive"] or 0)


def main(folders: list[Path], rule: str = "v2") -> None:
    rows = [score(f) for f in folders]
    if any(r["seed"] != 777 for r in rows):
        raise SystemExit("selection runs on seed 777 only")
    rows.sort(key=order(rule), reverse=True)
    print("| candidate | sweep-up bins tracked within 0.3 m/s (0.25-3.0) | step-sequence "
          "survivors (of 64) | score (v2) | top bin alive [m/s] |\n|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['candidate']} | {r['bins_tracked']} / 11 | {r['step_survivors']} | "
              f"{r['score']:.3f} | {r['top_bin_alive']} |")
    print(f"selected (rule {rule}): {rows[0]['candidate']}")


if __name__ == "__main__":
    args = sys.argv[1:]
    rule = "v2"
    if args[:1] == ["--rule"]:
        rule, args = args[1], args[2:]
    if rule not in ("v1", "v2"):
        raise SystemExit(f"--rule: v1 or v2, got {rule!r}")
    main([Path(a) for a in args], rule)
