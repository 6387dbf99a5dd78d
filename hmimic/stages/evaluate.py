"""Stage `evaluate`: the paper's experiments on a trained run, written as a report folder.

Each protocol is one module of hmimic.stages.protocols (its run, report section and summary);
the measuring is hmimic.eval.protocols'. This stage runs the chosen ones and writes their
tables (Parquet), figures (PNG), optional videos (MP4) and one report.md linking everything.
Every env here starts from the stand pose, with pushes off unless the protocol scripts them and
episodes long enough that only falls end them. Environment 0 of each batch has the nominal
physics; the others draw theirs from the training randomisation ranges."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hmimic.errors import ConfigError
from hmimic.eval.config import EvaluateConfig
from hmimic.eval.gait import ContactRule
from hmimic.io.artifacts import make_meta, write_json
from hmimic.robot.spec import ResolvedRobot
from hmimic.stages._checkpoint import run_config
from hmimic.stages._files import locked_output, previous_outputs, remove_stale
from hmimic.stages._index import read_index
from hmimic.stages._sim import index_robot
from hmimic.stages.protocols import PROTOCOLS, Context
from hmimic.stages.protocols.common import PUSH_MAGNITUDES, STAIR_HEIGHTS_M
from hmimic.stages.protocols.report import write_report

__all__ = ["DEFAULT_INDEX", "Context", "gait_index", "run_evaluate"]

DEFAULT_INDEX = Path("data/processed/retarget/index.json")


def _check_index_robot(index: Path, robot: ResolvedRobot) -> None:
    """The gait protocol's clips must be retargeted to the robot the policy drives."""
    made_for = index_robot(index)
    if made_for is not None and not made_for.same_robot(robot.spec):
        raise ConfigError(f"{index}: clips retargeted to robot {made_for.spec.name!r}, but the "
                          f"policy drives {robot.spec.name!r}; give --index of that robot's "
                          "clips (hmimic retarget --robot ...)")


def gait_index(run: Path, index: Path | None) -> Path:
    """The gait protocol's clips: `index` where given, else the dataset index the run trained
    on (its config.json's inputs) where that file is here, else the default JAXON index."""
    if index is not None:
        return index
    _, saved = run_config(run)
    trained = saved.get("meta", {}).get("inputs", {}).get("index", {}).get("path")
    return Path(trained) if trained and Path(trained).is_file() else DEFAULT_INDEX


@locked_output("out", "evaluate")
def run_evaluate(run: Path, robot: ResolvedRobot | None, index: Path | None,
                 out: Path, cfg: EvaluateConfig,
                 progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    protocols, seed = list(cfg.protocols), cfg.seed
    if {"gait", "transitions"} & set(protocols):  # their clips (transitions: where present)
        index = gait_index(run, index)
    if "gait" in protocols:
        assert index is not None
        if not index.is_file():
            raise ConfigError(f"--index: {index} not found (run 'hmimic retarget' first)")
        read_index(index)  # a malformed index fails now, before the policy is loaded
    ctx = Context(run, robot, seed)
    if "gait" in protocols and index is not None:
        _check_index_robot(index, ctx.tp.resolved)
    out.mkdir(parents=True, exist_ok=True)
    previous = previous_outputs(out)
    results: dict[str, Any] = {}
    timing: dict[str, float] = {}
    for p in protocols:
        if progress:
            progress(p)
        t0 = time.perf_counter()
        results[p] = PROTOCOLS[p].run(ctx, out, cfg, index)
        timing[p] = time.perf_counter() - t0
    inputs: dict[str, str | Path] = {"checkpoint": ctx.tp.checkpoint,
                                     "robot_model": Path(ctx.tp.resolved.model_path)}
    if index is not None and "gait" in protocols:
        inputs["index"] = index
    config = cfg.model_dump(mode="json") | {
              "contact_rule": ContactRule().as_dict(),
              "push_magnitudes_m_s": PUSH_MAGNITUDES.tolist(),
              "stair_heights_m": list(STAIR_HEIGHTS_M)}
    written = sorted({f for r in results.values() for f in r.get("files", [])}
                     | {"summary.json", "report.md"})
    summary = summarize(results) | {"timing_s": timing,
                                    "meta": make_meta(config, inputs), "files": written,
                                    "schema": {"name": "hmimic.evaluation", "version": 1}}
    write_json(out / "summary.json", summary)
    write_report(out, ctx.run.name, results, summary, ctx.cfg)
    remove_stale(out, previous, set(written))
    return summary


def summarize(results: dict[str, Any]) -> dict[str, Any]:
    """JSON-safe tables of every protocol that ran, in the registry's order."""
    s: dict[str, Any] = {}
    for name, protocol in PROTOCOLS.items():
        if name in results:
            s |= protocol.summary(results[name])
    return s
