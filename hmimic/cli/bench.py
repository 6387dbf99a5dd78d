"""`hmimic bench ...`: stage throughput next to the limit it is measured against."""

from __future__ import annotations

import json
from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, console, flag, user_errors
from hmimic.io.artifacts import write_json
from hmimic.io.datadir import find_clips, resolve_data_dir
from hmimic.stages._robot import ROBOT_HELP, ROBOT_HELP_NO_INPUT, resolve_robot
from hmimic.stages.bench import bench_bvh, bench_retarget

app = typer.Typer(rich_markup_mode=None, help="Benchmarks (throughput against a stated limit).",
                  no_args_is_help=True)


@app.command("bvh")
@user_errors
def bvh(clips: list[Path] = typer.Argument(None, metavar="CLIP.bvh",
                                           help="BVH files (default: all in the data dir)"),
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
def retarget(clip: Path = typer.Argument(None, metavar="CLIP.bvh",
                                         help="BVH clip (default: cmu_02_01_walk.bvh)"),
             robot: str = typer.Option(None, "--robot", help=ROBOT_HELP_NO_INPUT),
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
def sim(envs: int = typer.Option(64, "--envs", min=1, help="Number of environments"),
        seconds: float = typer.Option(5.0, "--seconds",
                                      help="Measuring time per side (all rounds)"),
        threads: int = typer.Option(2, "--threads", help="Rollout threads"),
        randomize: bool = flag(False, "--randomize/--no-randomize", help="Randomised "
                                       "physics per episode and pushes in the env (else the "
                                       "nominal physics)"),
        pool: int = typer.Option(0, "--pool", min=0, help="With --randomize: K shared model "
                                 "variants (0: one copy per environment)"),
        backend: str = typer.Option("mujoco", "--backend", help="Physics: mujoco (C, CPU "
                                    "threads) or warp (MuJoCo Warp; the optional extra .[gpu])"),
        device: str = typer.Option("cpu", "--device", help="--backend warp: the Warp device "
                                   "(cpu, cuda, cuda:N)"),
        robot: str = typer.Option(None, "--robot", help=ROBOT_HELP_NO_INPUT),
        summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
        data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Env policy steps/s against raw batched MuJoCo stepping of the nominal model."""
    from hmimic.stages.bench import bench_sim

    res = bench_sim(resolve_robot(robot, data_dir), envs, seconds, threads, randomize, pool,
                    backend=backend, device=device)
    what = (f"randomised per episode + pushes, {'pool of ' + str(pool) if pool else 'a copy'}"
            f"{' per env' if not pool else ''}" if randomize else "nominal")
    t = Table(title=f"sim ({what}): {envs} envs, {threads} threads, {res['substeps']} x "
              f"{res['timestep_s'] * 1000:.0f} ms per policy step")
    cols = ["env steps/s", "raw nominal steps/s", "ratio"]
    row = [f"{res['env_steps_per_s']:,.0f}", f"{res['raw_policy_steps_per_s']:,.0f}",
           f"{res['ratio']:.2f}"]
    if randomize:
        cols += ["raw same-physics steps/s", "ratio"]
        row += [f"{res['raw_same_physics_steps_per_s']:,.0f}", f"{res['ratio_same_physics']:.2f}"]
    if backend == "warp":
        cols[1] = f"raw C MuJoCo ({res['raw_nominal_threads']} threads)"
        cols += [f"raw Warp ({device}) steps/s", "ratio"]
        row += [f"{res['raw_backend_steps_per_s']:,.0f}", f"{res['ratio_backend']:.2f}"]
    for col in cols:
        t.add_column(col, justify="right")
    t.add_row(*row)
    console.print(t)
    console.print(f"medians of {res['rounds']} interleaved rounds; raw nominal: bare rollout of "
                  "the nominal model, the limit; raw same-physics: bare rollout of the env's "
                  "own randomised models (its physics cost without the env)")
    if summary:
        write_json(summary, res)


@app.command("train")
@user_errors
def train(index: Path = typer.Option(Path("data/processed/retarget/index.json"), "--index",
                                     help="Dataset index of the retargeted clips"),
          iterations: int = typer.Option(4, "--iterations", min=1,
                                         help="Training iterations per round (after one warm-up)"),
          envs: int = typer.Option(None, "--envs", min=1,
                                   help="Environments [default: the preset's]"),
          preset: str = typer.Option("demo", "--preset", help="demo or paper"),
          compile_loss: bool = flag(None, "--compile/--no-compile",
                                    help="torch.compile the PPO loss [default: the preset's]"),
          rounds: int = typer.Option(5, "--rounds", min=1, help="Interleaved rounds of "
                                     "training and env-only stepping (the median is shown)"),
          robot: str = typer.Option(None, "--robot", help=ROBOT_HELP.replace("artifact", "index")),
          summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
          data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Training samples/s against env-only stepping, and the update cost per sample."""
    from hmimic.stages.bench import bench_train

    res = bench_train(resolve_robot(robot, data_dir) if robot else None, index, iterations,
                      envs, preset, compile_loss, rounds)
    what = preset + (", compiled loss" if res["compile"] else "")
    t = Table(title=f"train ({what}): {res['num_envs']} envs x {res['steps_per_env']} steps "
                    "per iteration")
    for col in ("train samples/s", "env-only steps/s", "ratio", "collect s/it", "update s/it",
                "update us/sample"):
        t.add_column(col, justify="right")
    t.add_row(f"{res['train_samples_per_s']:,.0f}", f"{res['env_only_steps_per_s']:,.0f}",
              f"{res['ratio']:.2f}", f"{res['collect_s_per_iteration']:.3f}",
              f"{res['update_s_per_iteration']:.3f}", f"{res['update_us_per_sample']:.1f}")
    console.print(t)
    console.print(f"median of {res['rounds']} interleaved rounds (ratios "
                  f"{', '.join(f'{r:.2f}' for r in res['ratios'])}); env-only: the trainer's own "
                  "environments (same randomisation and pushes) stepped with the stand pose")
    if summary:
        write_json(summary, res)


#: the PPO defaults measured against SB3 (issue 11): no value clip in raw return units, rewards
#: scaled by the running return std, time-outs bootstrapped from the final observation,
#: orthogonal initialisation
PPO_FIXES = {"value_clip": None, "normalize_returns": True, "timeout_bootstrap": "final",
             "init": "orthogonal"}


def _variants(specs: list[str] | None) -> dict[str, dict]:
    """NAME=k:v,k:v (values as YAML); default: `fixed` (PPO_FIXES)."""
    import yaml

    if not specs:
        return {"fixed": PPO_FIXES}
    out: dict[str, dict] = {}
    for s in specs:
        name, _, body = s.partition("=")
        kv = [p.split(":", 1) for p in body.split(",") if p]
        out[name] = {k: yaml.safe_load(v) for k, v in kv}
    return out


@app.command("ppo")
@user_errors
def ppo(tasks: list[str] = typer.Option(["Hopper-v5", "Walker2d-v5"], "--task",
                                        help="gymnasium task (repeat for several)"),
        algos: list[str] = typer.Option(["hmimic", "sb3"], "--algo", help="hmimic and/or sb3"),
        seeds: int = typer.Option(5, "--seeds", min=1, help="Seeds per task and algorithm"),
        steps: int = typer.Option(300_000, "--steps", min=1, help="Environment steps per run"),
        every: int = typer.Option(50_000, "--every", min=1, help="Evaluate every N samples"),
        episodes: int = typer.Option(10, "--episodes", min=1, help="Deterministic episodes"),
        variant: list[str] = typer.Option(None, "--variant", help="hmimic config variant: "
                                          "NAME=key:value,key:value (default: fixed)"),
        jobs: int = typer.Option(2, "--jobs", min=1, help="Runs in parallel (one core each)"),
        output: Path = typer.Option(Path("reports/bench_ppo"), "-o", "--output",
                                    help="Folder of the runs (finished ones are reused) and "
                                         "the table"),
        summary: Path = typer.Option(None, "--summary", help="Write the results as JSON")
        ) -> None:
    """hmimic's PPO (the trainer's algorithm object) against stable-baselines3 on gymnasium
    MuJoCo tasks, same rollout settings; finished runs in -o are reused."""
    from hmimic.stages.bench_ppo import run_bench_ppo

    def show(job: dict, last: dict) -> None:
        console.print(f"{job['task']} {job['variant']} seed {job['seed']}: return "
                      f"{last['return']:.0f} at {last['samples']:,} samples, "
                      f"{last['wall_s']:.0f} s")

    res = run_bench_ppo(output, tasks, algos, seeds, steps, every, episodes,
                        _variants(variant), jobs, show)
    t = Table(title=f"PPO on gymnasium tasks: median deterministic return over {seeds} seeds")
    for col in ("task", "algo", "variant", "samples", "median", "min", "max",
                "ratio to sb3", "wall s", "cpu s"):
        t.add_column(col, justify="left" if col in ("task", "algo", "variant") else "right")
    for r in res["table"]:
        t.add_row(r["task"], r["algo"], r["variant"], f"{r['samples']:,}", f"{r['median']:.0f}",
                  f"{r['min']:.0f}", f"{r['max']:.0f}", f"{r['ratio_to_sb3']:.2f}",
                  f"{r['wall_s_median']:.0f}", f"{r['cpu_s_median']:.0f}")
    console.print(t)
    console.print(f"results: {output / 'results.parquet'}, curves: {output / 'curves.png'}")
    if summary:
        write_json(summary, res)


@app.command("physics")
@user_errors
def physics(run: Path = typer.Option(Path("models/wgan-sb-stand"), "--run",
                                     help="Trained run whose policy stands under pushes"),
            index: Path = typer.Option(Path("data/processed/retarget/index.json"), "--index",
                                       help="Dataset index (its walk clips are tracked)"),
            envs: int = typer.Option(8, "--envs", min=1, help="Environments per candidate"),
            robot: str = typer.Option(None, "--robot", help="Robot (default: the run's)"),
            summary: Path = typer.Option(None, "--summary", help="Write the results as JSON"),
            data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """The longest physics step that keeps standing, tracking and heel-strike forces
    unchanged (against 5 ms x 4)."""
    from hmimic.stages.bench_physics import bench_physics

    df = bench_physics(run, index, resolve_robot(robot, data_dir) if robot else None,
                       envs=envs, progress=lambda r: console.print(
                           f"[dim]{r['timestep_ms']:g} ms x {r['substeps']} done[/]"))
    t = Table(title="physics step (policy at 50 Hz): behaviour against 5 ms x 4")
    cols = [("timestep ms", "timestep_ms", "{:g}"), ("substeps", "substeps", "{}"),
            ("stand 20 s pushes", "stand_push_survival", "{:.2f}"),
            ("track err rad", "tracking_err_mean_rad", "{:.4f}"),
            ("heel force N", "heel_strike_force_n", "{:.0f}"),
            ("env steps/s", "env_steps_per_s", "{:,.0f}"), ("holds", "holds", "{}")]
    for head, _, _ in cols:
        t.add_column(head, justify="right")
    for _, r in df.iterrows():
        t.add_row(*[fmt.format(r[k]) for _, k, fmt in cols])
    console.print(t)
    if summary:
        write_json(summary, json.loads(df.to_json(orient="records")))
