"""`hmimic evaluate RUN`: standing under pushes and forward speed (fixed evaluation seed)."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, console, user_errors
from hmimic.io.artifacts import write_json
from hmimic.stages.common import default_urdf
from hmimic.stages.evaluate import evaluate_run


@user_errors
def evaluate(run: Path = typer.Argument(..., help="Run folder (or its checkpoint.pt)"),
             envs: int = typer.Option(32, "--envs"), seed: int = typer.Option(12345, "--seed"),
             robot: Path = typer.Option(None, "--robot", help="Robot URDF"),
             summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
             data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """20 s episodes from the stand pose with random pushes: survival and forward speed."""
    res = evaluate_run(run, robot or default_urdf(data_dir), envs, seed)
    t = Table(title=f"evaluate {run} ({envs} envs, seed {seed}, pushes on, 20 s)")
    for col in ("command", "episode length / max", "mean length s", "mean forward speed m/s"):
        t.add_column(col, justify="left" if col == "command" else "right")
    rows = [("stand_pushes", "stand (0 m/s)")] + [
        (k, k.replace("forward_", "forward ") + " m/s") for k in res if k.startswith("forward_")]
    for key, label in rows:
        r = res[key]
        t.add_row(label, f"{r['mean_episode_length_fraction']:.2f}",
                  f"{r['mean_episode_length_s']:.1f}", f"{r['mean_speed_m_s']:.2f}")
    console.print(t)
    if summary:
        write_json(summary, res)
