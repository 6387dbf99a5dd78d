"""`hmimic retarget CLIP.bvh...`: constrained multi-objective IK onto the robot."""

from __future__ import annotations

import json
from pathlib import Path

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn
from rich.table import Table

from hmimic.cli._common import (
    DATA_DIR_HELP,
    console,
    err_console,
    flag,
    parse_overrides,
    user_errors,
)
from hmimic.io.artifacts import write_json
from hmimic.retarget.config import RetargetConfig
from hmimic.stages._config import resolve
from hmimic.stages._robot import ROBOT_HELP, resolve_robot
from hmimic.stages.retarget import run_retarget

COLUMNS = [("clip", "clip", "{}"), ("T", "frames", "{}"),
           ("key\ncm", "key_joint_err_mean_m", "{:.2f}"),
           ("rot\ndeg", "ee_rot_err_mean_rad", "{:.1f}"),
           ("skate\ncm/s", "foot_skate_mean_m_s", "{:.1f}"),
           ("pen\nmm", "penetration_max_m", "{:.1f}"),
           ("q/dq\nviol", "violations", "{}"),
           ("fail", "solver_failures", "{}"), ("fr/s", "solve_frames_per_s", "{:.0f}"),
           ("flag", "flagged", "{}")]
SCALE = {"key_joint_err_mean_m": 100, "foot_skate_mean_m_s": 100, "penetration_max_m": 1000,
         "ee_rot_err_mean_rad": 57.29577951308232}


@user_errors
def retarget(
    clips: list[Path] = typer.Argument(..., metavar="CLIP.bvh",
                                       help="BVH clips (several skeleton families may mix)"),
    robot: str = typer.Option(None, "--robot", help=ROBOT_HELP.replace("artifact", "binding")),
    binding: list[Path] = typer.Option(None, "--binding", help="Binding artifact(s)"),
    manifest: Path = typer.Option(None, "--manifest", help="Clip manifest YAML: labels and "
                                  "label probabilities (default: the bundled clips.yaml)"),
    output: Path = typer.Option(Path("data/processed/retarget"), "-o", "--output",
                                help="Folder for the clips, their filmstrips and index.json"),
    fps: float = typer.Option(None, "--fps", help="Output rate [Hz]; must be the policy rate "
                              "[default: 50]"),
    stand_seconds: float = typer.Option(5.1, "--stand-seconds",
                                        help="Length of the synthesised stand clip (0: none)"),
    jobs: int = typer.Option(1, "--jobs", min=1, help="Parallel processes"),
    force: bool = flag(False, "--force", help="Redo clips whose inputs are unchanged"),
    keep_flagged: bool = flag(False, "--keep-flagged", help="Keep clips below the quality "
                              "thresholds in the index (they are written either way)"),
    config: Path = typer.Option(None, "--config", help="Retarget config YAML"),
    set_: list[str] = typer.Option(None, "--set", help="Override a config field: key=value"),
    summary: Path = typer.Option(None, "--summary", help="Write the per-clip report as JSON"),
    data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP),
) -> None:
    """Retarget clips: key-joint and end-effector targets, IK under hard limits, post-processing.

    Config precedence: defaults < --config < explicit flags < --set."""
    cfg = resolve(RetargetConfig, config_file=config, flags={"fps": fps},
                  sets=parse_overrides(set_), source="retarget config")
    robot_ref = resolve_robot(robot, data_dir) if robot or not binding else None
    with Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=console, transient=True) as bar:
        task = bar.add_task("retargeting", total=len(clips))
        reports, index = run_retarget(clips, robot_ref, output, cfg, binding or None, jobs,
                                      force, keep_flagged, lambda r: bar.advance(task),
                                      stand_seconds, manifest)
    table = Table(title=f"retarget -> {output} ({cfg.weights} weights, {cfg.solver})")
    for head, _, _ in COLUMNS:
        table.add_column(head, justify="left" if head == "clip" else "right",
                         no_wrap=head == "clip")
    for r in reports:
        r = {k: 0 for _, k, _ in COLUMNS if k != "solve_frames_per_s"} | r  # (up to date: -)
        r = r | {"violations": r["joint_limit_violations"] + r["joint_vel_limit_violations"]}
        cells = [fmt.format(r[k] * SCALE.get(k, 1)) if k in r else "-" for _, k, fmt in COLUMNS]
        cells[0] = Path(cells[0]).stem
        cells[-1] = "yes" if r["flagged"] else "no"
        table.add_row(*cells)
    console.print(table)
    console.print("[dim]T: output frames; key: mean key-joint position error; rot: mean "
                  "end-effector orientation error; skate: sole speed in detected contact; pen: "
                  "deepest sole penetration; q/dq viol: frames outside position / velocity "
                  "limits (hard limits: 0); fail: frames the solver did not converge; fr/s: IK "
                  "frames per second; flag: quality below the thresholds (left out of the "
                  "index unless --keep-flagged)[/]")
    if summary:
        write_json(summary, reports)
    if index is None:
        err_console.print("[yellow]warning:[/] no dataset index written: it would hold no "
                          "motion clip (flagged clips are left out unless --keep-flagged)")
        return
    console.print(f"dataset index: {index}")
    dropped = json.loads(index.read_text()).get("dropped_labels") or []
    if dropped:
        err_console.print(f"[yellow]warning:[/] no clip for label(s) {', '.join(dropped)} "
                          "(flagged clips are left out unless --keep-flagged): the label "
                          "probabilities are renormalised over the labels present")
