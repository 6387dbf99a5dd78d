"""report.md of an evaluation: a header (version, commit, seed, which physics), then each
protocol's section in the registry's order, then the videos."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from hmimic.io.artifacts import atomic_path
from hmimic.stages.protocols import PROTOCOLS


def randomisation_note(cfg: Any) -> str:
    """Which physics the evaluation's environments run: environment 0 the nominal, the others
    a draw from the config's randomisation ranges, which the run trained under or not."""
    trained = bool(getattr(getattr(cfg, "env", None), "randomization", None)
                   and cfg.env.randomization.enabled)
    return ("Environment 0 of each batch has the nominal physics, the others draw theirs from "
            "the randomisation ranges the run trained under." if trained else
            "Environment 0 of each batch has the nominal physics, the others draw theirs from "
            "the config's randomisation ranges, which this run did not train under "
            "(env.randomization.enabled false).")


def write_report(out: Path, run_name: str, results: dict[str, Any], summary: dict[str, Any],
                 cfg: Any) -> Path:
    """report.md: a header, then one section per protocol run (in PROTOCOLS' order), videos."""
    meta = summary["meta"]
    lines = [f"# Evaluation of `{run_name}`", "",
             f"hmimic {meta['hmimic_version']} at commit {meta['git_commit']}; seed "
             f"{meta['config']['seed']}; deterministic actions. Every number below comes from "
             "the simulated physics (body positions, contact sensors), not from the policy's "
             f"outputs. {randomisation_note(cfg)} Contact rule: "
             f"`{json.dumps(meta['config']['contact_rule'])}`.", ""]
    for name, protocol in PROTOCOLS.items():
        if name in results:
            lines += protocol.section(results[name])
    figs = [f for p in results.values() for f in p.get("files", []) if f.endswith(".mp4")]
    if figs:
        lines += ["## Videos", ""] + [f"- [{f}]({f})" for f in figs] + [""]
    path = out / "report.md"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return path
