"""`hmimic evaluate RUN`: the paper's experiments as one report; `--compare` for the losses."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import (
    DATA_DIR_HELP,
    console,
    err_console,
    flag,
    parse_overrides,
    user_errors,
)
from hmimic.errors import ConfigError
from hmimic.eval.config import ALL_PROTOCOLS, PROTOCOLS, EvaluateConfig
from hmimic.io.artifacts import write_json
from hmimic.stages._compare import compare_runs
from hmimic.stages._config import resolve
from hmimic.stages._robot import resolve_robot
from hmimic.stages.evaluate import run_evaluate


@user_errors
def evaluate(run: list[Path] = typer.Argument(..., metavar="RUN",
                                              help="Run folder (or its checkpoint.pt); "
                                              "several with --compare"),
             protocol: str = typer.Option(None, "--protocol",
                                          help=f"{'|'.join(ALL_PROTOCOLS)}|all, or a comma "
                                               f"list [default: {','.join(PROTOCOLS)}]"),
             output: Path = typer.Option(None, "-o", "--output",
                                         help="Report folder (default reports/RUN_NAME)"),
             seed: int = typer.Option(None, "--seed", help="Evaluation seed [default: 12345]"),
             envs: int = typer.Option(None, "--envs", min=1,
                                      help="Environments per batch of the sweep, turn, stairs "
                                           "and transitions protocols; the gait protocol runs "
                                           "envs // 4 per clip (at least 2) [default: 8]"),
             push_reps: int = typer.Option(None, "--push-reps", min=1,
                                           help="Episodes per push-matrix cell [default: 2]"),
             v_max: float = typer.Option(None, "--max", help="Sweep top speed [m/s] (default: "
                                         "the run's commanded upper bound)"),
             video: bool = flag(None, "--video/--no-video",
                                        help="MP4 of the sweep and a push sequence, and "
                                             "rendered gait frames beside each walk clip "
                                             "(needs MUJOCO_GL=egl without a display)"),
             heading_hold: float = typer.Option(None, "--heading-hold", min=0.0,
                                                help="gait: heading mode, yaw command = GAIN "
                                                     "x heading error [1/s] (default: off)"),
             compare: bool = flag(False, "--compare",
                                          help="Compare the training metrics of several runs"),
             index: Path = typer.Option(None, "--index",
                                        help="Dataset index (reference clips for `gait`) "
                                             "[default: the one the run trained on, else "
                                             "data/processed/retarget/index.json]"),
             robot: str = typer.Option(None, "--robot", help="Robot (default: the run's)"),
             summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
             config: Path = typer.Option(None, "--config", help="Evaluate config YAML"),
             set_: list[str] = typer.Option(None, "--set", help="Override a field: key=value"),
             data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Velocity sweep, gait vs reference (with W-1), push matrix, standing under pushes,
    stairs, sim-to-sim."""
    if compare:
        out = output or Path("reports") / ("compare_" + "_".join(r.name for r in run))
        res = compare_runs(run, out)
        console.print(f"comparison: {out / 'compare.md'}")
        if summary:
            write_json(summary, res)
        return
    if len(run) != 1:
        raise ConfigError("evaluate: give one run (or --compare with several)")
    r = run[0]
    name = (r if r.is_dir() else r.parent).name
    out = output or Path("reports") / name
    protos = (None if protocol is None else list(ALL_PROTOCOLS) if protocol == "all"
              else [p.strip() for p in protocol.split(",")])
    cfg = resolve(EvaluateConfig, config_file=config, sets=parse_overrides(set_), flags={
        "protocols": protos, "seed": seed, "envs": envs, "push_reps": push_reps,
        "v_max": v_max, "video": video, "heading_hold_gain": heading_hold},
        source="--protocol/evaluate config")
    res = run_evaluate(r, resolve_robot(robot, data_dir) if robot else None, index, out, cfg,
                       progress=lambda p: err_console.print(f"[dim]evaluate: {p} ...[/]"))
    _print(res)
    console.print(f"report: {out / 'report.md'}")
    if summary:
        write_json(summary, res)


def _print(res: dict) -> None:
    if "sweep" in res:
        t = Table(title="velocity sweep (physics)")
        cols = ["bin_m_s", "gait", "speed_heading_m_s", "yaw_rate_deg_s", "step_freq_hz_l",
                "stride_m", "clearance_m", "slip_m_s", "falls"]
        for c in cols:
            t.add_column(c.replace("_m_s", " m/s"), justify="right")
        for row in res["sweep"]["table"]:
            t.add_row(*[f"{row[c]:.2f}" if isinstance(row[c], float) else str(row[c])
                        for c in cols])
        console.print(t)
    if "stand" in res:
        st = res["stand"]
        lo, hi = st["survival_ci95"]
        console.print(f"stand {st['seconds']:g} s under pushes: survival {st['survival']:.2f} "
                      f"of {st['episodes']} episodes (95 % interval {lo:.2f}-{hi:.2f})")
    if "push" in res:
        for name, rows in res["push"].items():
            worst = min(rows, key=lambda x: (x["survival"], x["magnitude_m_s"]))
            at05 = [x["survival"] for x in rows if abs(x["magnitude_m_s"] - 0.5) < 1e-6]
            console.print(f"push {name}: survival up to 0.5 m/s min {min(at05):.2f}; worst cell "
                          f"{worst['direction']} {worst['magnitude_m_s']:.1f} m/s "
                          f"({worst['survival']:.2f})")
