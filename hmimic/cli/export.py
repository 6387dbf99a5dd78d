"""`hmimic export RUN [--onnx] [-o FILE]`."""

from __future__ import annotations

from pathlib import Path

import typer

from hmimic.cli._common import DATA_DIR_HELP, console, user_errors
from hmimic.stages.common import default_urdf
from hmimic.stages.export import export_run


@user_errors
def export(run: Path = typer.Argument(..., help="Run folder (or its checkpoint.pt)"),
           onnx: bool = typer.Option(True, "--onnx/--no-onnx", help="Also write ONNX"),
           output: Path = typer.Option(None, "-o", "--output",
                                       help="Base name (default RUN/policy)"),
           robot: Path = typer.Option(None, "--robot", help="Robot URDF"),
           data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """TorchScript/ONNX policy with the normaliser folded in, and its layout JSON."""
    out = output or (run if run.is_dir() else run.parent) / "policy"
    res = export_run(run, robot or default_urdf(data_dir), out, onnx)
    for k, v in res.items():
        console.print(f"{k}: {v}")
