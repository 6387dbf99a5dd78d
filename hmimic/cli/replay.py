"""`hmimic replay CLIP.parquet`: play a retargeted clip in the sim model."""

from __future__ import annotations

from pathlib import Path

import typer

from hmimic.cli._common import DATA_DIR_HELP, console, err_console, flag, user_errors
from hmimic.io.artifacts import write_json
from hmimic.sim.config import SimConfig
from hmimic.stages._robot import resolve_robot
from hmimic.stages.sim import replay as run_replay


@user_errors
def replay(clip: Path = typer.Argument(..., metavar="CLIP", help="Retargeted clip (Parquet)"),
           robot: str = typer.Option(None, "--robot", help="Robot (default: the clip's)"),
           physics: bool = flag(False, "--physics", help="Track it with the PD control"),
           hold_base: bool = flag(False, "--hold-base",
                                          help="With --physics: the base follows the clip"),
           video: Path = typer.Option(None, "--video", help="Write an MP4 (MuJoCo rendering)"),
           summary: Path = typer.Option(None, "--summary", help="Write the report as JSON"),
           data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Play a clip kinematically, or track it in physics and report the tracking error."""
    rep = run_replay(clip, resolve_robot(robot, data_dir) if robot else None, SimConfig(),
                     physics, hold_base,
                     video)
    if physics:
        console.print(f"{clip.name}: {rep['frames']} frames tracked "
                      f"({'base held' if hold_base else 'base free'}); joint error mean "
                      f"{rep['joint_err_mean_rad']:.4f} rad, max {rep['joint_err_max_rad']:.3f}"
                      f" rad; lowest base {rep['min_base_height_m']:.2f} m; finite "
                      f"{rep['finite']}")
        if rep["fell"]:
            err_console.print(f"[yellow]the robot fell: its base went down to "
                              f"{rep['min_base_height_m']:.2f} m, below the robot's fall height "
                              f"{rep['fall_height_m']:.2f} m (--hold-base keeps it up)[/]")
    else:
        console.print(f"{clip.name}: {rep['frames']} frames played kinematically")
        if not video:
            err_console.print("[dim]nothing to look at without --video out.mp4 (or --physics "
                              "for the tracking error)[/]")
    if video:
        console.print(f"video: {rep['video']}")
    if summary:
        write_json(summary, rep)
