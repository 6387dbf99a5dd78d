"""The README's results table, generated from each kept model's one canonical evaluation
(`models/RUN/evaluation/summary.json`, written by `hmimic evaluate RUN -o models/RUN/evaluation`):
so no figure in the README is typed by hand. `pipelines/readme_results.py` rewrites the block
between the README's markers; `tests/test_readme_results.py` fails when the two differ."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from hmimic.eval.targets import walk_target_checks

BEGIN, END = "<!-- results:begin (pipelines/readme_results.py) -->", "<!-- results:end -->"
WALKS = ("cmu_02_01_walk", "sfu_0005_Walking001")
HEADER = ["policy", "robot", "sweep: tracked within 0.3 m/s", "walking targets met "
          "(CMU 02_01 / SFU 0005)", "stand under pushes", "sim-to-sim setups survived",
          "evaluated at"]


def _summary(run: Path) -> dict[str, Any] | None:
    path = run / "evaluation" / "summary.json"
    return json.loads(path.read_text()) if path.is_file() else None


def _robot(run: Path) -> str:
    saved = json.loads((run / "config.json").read_text())
    return str(saved.get("robot", {}).get("spec", {}).get("name", "JAXON_JVRC"))


def _tracked_to(sweep: dict[str, Any]) -> str:
    """The longest run of consecutive command bins above 0.25 m/s whose mean speed is within
    0.3 m/s of the command with no falls, as its speed range."""
    best: tuple[float, float] | None = None
    cur: tuple[float, float] | None = None
    for r in sweep["table"]:
        lo, hi = (float(x) for x in r["bin_m_s"].split("-"))
        err = r.get("tracking_error_m_s")
        ok = lo >= 0.25 and err is not None and math.isfinite(err) and err <= 0.3 \
            and not r.get("falls", 0)
        cur = ((cur[0] if cur else lo), hi) if ok else None
        if cur and (best is None or cur[1] - cur[0] > best[1] - best[0]):
            best = cur
    return f"{best[0]:.2f}-{best[1]:.2f} m/s" if best else "-"


def _walk_targets(gait: dict[str, Any]) -> str:
    rows = {r["clip"]: r for r in gait["table"]}
    met = [f"{sum(walk_target_checks(rows[c]).values())}/7" if c in rows else "-" for c in WALKS]
    return " / ".join(met)


def _stand(stand: dict[str, Any]) -> str:
    lo, hi = stand["survival_ci95"]
    return f"{stand['survival']:.0%} of {stand['episodes']} ({lo:.0%}-{hi:.0%})"


def _sim2sim(s2s: dict[str, Any]) -> str:
    t = s2s["table"]
    return f"{sum(r['survival'] == 1.0 for r in t)}/{len(t)}"


def _sim2sim_sweep(r: dict[str, Any]) -> str:
    """The standalone runner's sweep (issue 39's policy): changed setups survived."""
    return f"{r['survived_changed']}/{r['changed']} (sweep to {r['v_max']:g} m/s)"


def result_row(run: Path) -> list[str]:
    s = _summary(run)
    if s is None:
        return [f"`{run.name}`", _robot(run), "-", "-", "-", "-", "not evaluated"]
    meta = s.get("meta", {})
    seed = meta.get("config", {}).get("seed", "?")
    return [f"`{run.name}`", _robot(run),
            _tracked_to(s["sweep"]) if "sweep" in s else
            _tracked_to({"table": [r for r in s["transitions"]["table"] if r["phase"] == "up"]})
            if "transitions" in s else "-",
            _walk_targets(s["gait"]) if "gait" in s else "-",
            _stand(s["stand"]) if "stand" in s else "-",
            _sim2sim(s["sim2sim"]) if "sim2sim" in s else
            _sim2sim_sweep(s["sim2sim_sweep"]) if "sim2sim_sweep" in s else "-",
            f"{str(meta.get('git_commit', '?'))[:7]}, seed {seed}"]


def results_block(models: Path) -> str:
    """The Markdown table, one row per kept model (every folder of `models` with a checkpoint),
    between the markers."""
    runs = sorted(p.parent for p in models.glob("*/checkpoint.pt")
                  if not p.parent.is_symlink())  # an old name kept as a link to a kept model
    lines = [BEGIN, "| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(result_row(r)) + " |" for r in runs]
    return "\n".join(lines + [END])


def rewrite_readme(readme: Path, models: Path) -> bool:
    """Replace the README's block; True if it changed."""
    text = readme.read_text()
    start, end = text.index(BEGIN), text.index(END) + len(END)
    new = text[:start] + results_block(models) + text[end:]
    if new != text:
        readme.write_text(new)
    return new != text


def readme_block(readme: Path) -> str:
    text = readme.read_text()
    return text[text.index(BEGIN):text.index(END) + len(END)]
