"""Stage `export`: a trained run -> TorchScript + ONNX policy and a layout JSON (policy.json,
complete for deployment with `hmimic deploy`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hmimic.robot.spec import ResolvedRobot
from hmimic.stages._policy import load_policy, write_policy_files


def export_run(run: Path, robot: ResolvedRobot | None, out: Path,
               onnx: bool = True) -> dict[str, Any]:
    return write_policy_files(load_policy(run, robot), out, onnx)
