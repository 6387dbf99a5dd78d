"""`hmimic play RUN`: the policy live in MuJoCo's viewer, steered with the arrow keys."""

from __future__ import annotations

from pathlib import Path

import typer

from hmimic.cli._common import DATA_DIR_HELP, console, user_errors
from hmimic.stages._robot import resolve_robot


@user_errors
def play(run: Path = typer.Argument(..., metavar="RUN", help="Run folder (or its checkpoint.pt)"),
         robot: str = typer.Option(None, "--robot", help="Robot (default: the run's)"),
         seed: int = typer.Option(0, "--seed", help="Seed of the environment"),
         data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Run a trained policy live: up/down arrows set the speed, left/right the turn rate,
    space stops; the overlay shows the command beside the measured speed."""
    from hmimic.stages.play import run_play

    steps = run_play(run, resolve_robot(robot, data_dir) if robot else None, seed)
    console.print(f"played {steps} policy steps")
