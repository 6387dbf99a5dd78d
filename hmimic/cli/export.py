"""`hmimic export RUN [--onnx] [-o FOLDER]`."""

from __future__ import annotations

from pathlib import Path

import typer

from hmimic.cli._common import DATA_DIR_HELP, SUMMARY_HELP, console, flag, user_errors
from hmimic.io.artifacts import write_json
from hmimic.stages._robot import resolve_robot
from hmimic.stages.export import export_run


@user_errors
def export(run: Path = typer.Argument(..., metavar="RUN", help="Run folder (or its checkpoint.pt)"),
           onnx: bool = flag(True, "--onnx/--no-onnx", help="Also write ONNX"),
           output: Path = typer.Option(None, "-o", "--output",
                                       help="Folder for policy.ts, policy.onnx and policy.json "
                                            "(default exports/RUN_NAME; a run folder is never "
                                            "written unless -o names it)"),
           summary: Path = typer.Option(None, "--summary", help=SUMMARY_HELP),
           robot: str = typer.Option(None, "--robot", help="Robot (default: the run's)"),
           data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """TorchScript/ONNX policy with the normaliser folded in, and its layout JSON."""
    name = (run if run.is_dir() else run.parent).name
    out = (output or Path("exports") / name) / "policy"
    res = export_run(run, resolve_robot(robot, data_dir) if robot else None, out, onnx)
    for k, v in res.items():
        console.print(f"{k}: {v}")
    if summary:
        write_json(summary, res)
