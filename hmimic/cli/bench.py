"""`hmimic bench ...`: stage throughput next to the limit it is measured against."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, console, user_errors
from hmimic.io.artifacts import write_json
from hmimic.io.datadir import find_clips, resolve_data_dir
from hmimic.stages._robot import ROBOT_HELP, resolve_robot
from hmimic.stages.bench import bench_bvh, bench_retarget

app = typer.Typer(help="Benchmarks (throughput against a stated limit).", no_args_is_help=True)


@app.command("bvh")
@user_errors
def bvh(clips: list[Path] = typer.Argument(None, help="BVH files (default: all in the data dir)"),
        repeat: int = typer.Option(5, help="Repetitions; the best time is kept"),
        summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
        data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """BVH parsing and forward kinematics, against numpy's float parsing of the same text."""
    rows = bench_bvh(clips or find_clips(resolve_data_dir(data_dir)), repeat)
    t = Table(title="bvh: parse + FK (one core)")
    cols = ("clip", "frames", "parse frames/s", "limit: np float parse", "ratio", "FK frames/s")
    for col in cols:
        t.add_column(col, justify="left" if col == "clip" else "right")
    for r in rows:
        t.add_row(r["clip"], str(r["frames"]), f"{r['parse_frames_per_s']:,.0f}",
                  f"{r['numpy_float_parse_frames_per_s']:,.0f}", f"{r['parse_ratio']:.2f}",
                  f"{r['fk_frames_per_s']:,.0f}")
    console.print(t)
    if summary:
        write_json(summary, rows)


@app.command("retarget")
@user_errors
def retarget(clip: Path = typer.Argument(None, help="BVH clip (default: cmu_02_01_walk.bvh)"),
             robot: str = typer.Option(None, "--robot", help=ROBOT_HELP),
             summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
             data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """IK frames/s on one core, against a per-frame mink differential-IK baseline."""
    root = resolve_data_dir(data_dir)
    res = bench_retarget(clip or root / "mocap/cmu_02_01_walk.bvh",
                         resolve_robot(robot, data_dir))
    t = Table(title=f"retarget IK on {res['clip']} ({res['frames']} frames, one core)")
    for col in ("solver", "frames/s", "key err mean cm", "q viol", "dq viol"):
        t.add_column(col, justify="left" if col == "solver" else "right")
    for name in ("hmimic", "mink"):
        r = res[name]
        t.add_row(name, f"{r['frames_per_s']:,.0f}", f"{100 * r['key_joint_err_mean_m']:.2f}",
                  str(r["joint_limit_violations"]), str(r["joint_vel_limit_violations"]))
    console.print(t)
    ratio = res["hmimic"]["frames_per_s"] / res["mink"]["frames_per_s"]
    console.print(f"speed-up over mink: {ratio:.1f}x")
    if summary:
        write_json(summary, res)


@app.command("sim")
@user_errors
def sim(envs: int = typer.Option(64, "--envs", help="Number of environments"),
        seconds: float = typer.Option(5.0, "--seconds", help="Measuring time per side"),
        threads: int = typer.Option(2, "--threads", help="Rollout threads"),
        robot: str = typer.Option(None, "--robot", help=ROBOT_HELP),
        summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
        data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Env policy steps/s against raw batched MuJoCo stepping of the same model."""
    from hmimic.stages.bench import bench_sim

    res = bench_sim(resolve_robot(robot, data_dir), envs, seconds, threads)
    t = Table(title=f"sim: {envs} envs, {threads} threads, {res['substeps']} x "
              f"{res['timestep_s'] * 1000:.0f} ms per policy step")
    for col in ("env steps/s", "raw rollout policy steps/s", "ratio"):
        t.add_column(col, justify="right")
    t.add_row(f"{res['env_steps_per_s']:,.0f}", f"{res['raw_policy_steps_per_s']:,.0f}",
              f"{res['ratio']:.2f}")
    console.print(t)
    if summary:
        write_json(summary, res)


@app.command("train")
@user_errors
def train(index: Path = typer.Option(Path("data/processed/retarget/index.json"), "--index"),
          iterations: int = typer.Option(10, "--iterations"),
          envs: int = typer.Option(None, "--envs", help="Environments (default: the preset's)"),
          preset: str = typer.Option("demo", "--preset", help="demo or paper"),
          compile_loss: bool = typer.Option(False, "--compile",
                                            help="torch.compile the PPO loss"),
          robot: str = typer.Option(None, "--robot", help=ROBOT_HELP),
          summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
          data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Training samples/s against env-only stepping, and the update cost per sample."""
    from hmimic.stages.bench import bench_train

    res = bench_train(resolve_robot(robot, data_dir) if robot else None, index, iterations,
                      envs, preset, compile_loss)
    what = preset + (", compiled loss" if compile_loss else "")
    t = Table(title=f"train ({what}): {res['num_envs']} envs x {res['steps_per_env']} steps "
                    "per iteration")
    for col in ("train samples/s", "env-only steps/s", "ratio", "collect s/it", "update s/it",
                "update us/sample"):
        t.add_column(col, justify="right")
    t.add_row(f"{res['train_samples_per_s']:,.0f}", f"{res['env_only_steps_per_s']:,.0f}",
              f"{res['ratio']:.2f}", f"{res['collect_s_per_iteration']:.3f}",
              f"{res['update_s_per_iteration']:.3f}", f"{res['update_us_per_sample']:.1f}")
    console.print(t)
    if summary:
        write_json(summary, res)
