"""`hmimic export RUN [--onnx] [-o FILE]`."""

from __future__ import annotations

from pathlib import Path

import typer

from hmimic.cli._common import DATA_DIR_HELP, console, user_errors
from hmimic.stages._robot import resolve_robot
from hmimic.stages.export import export_run


@user_errors
def export(run: Path = typer.Argument(..., help="Run folder (or its checkpoint.pt)"),
           onnx: bool = typer.Option(True, "--onnx/--no-onnx", help="Also write ONNX"),
           output: Path = typer.Option(None, "-o", "--output",
                                       help="Base name of the files (default "
                                            "exports/RUN_NAME/policy; a run folder is never "
                                            "written unless -o says so)"),
           robot: str = typer.Option(None, "--robot", help="Robot (default: the run's)"),
           data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """TorchScript/ONNX policy with the normaliser folded in, and its layout JSON."""
    name = (run if run.is_dir() else run.parent).name
    out = output or Path("exports") / name / "policy"
    out.parent.mkdir(parents=True, exist_ok=True)
    res = export_run(run, resolve_robot(robot, data_dir) if robot else None, out, onnx)
    for k, v in res.items():
        console.print(f"{k}: {v}")
