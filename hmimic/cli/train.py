"""`hmimic train --loss wgan-sb`: PPO with an adversarial motion critic."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from hmimic.cli._common import (
    DATA_DIR_HELP,
    console,
    err_console,
    flag,
    parse_overrides,
    user_errors,
)
from hmimic.io.artifacts import write_json
from hmimic.rl.critic import LOSSES
from hmimic.stages._robot import ROBOT_HELP, resolve_robot
from hmimic.stages.train import check_output, resolve_config, run_train


@user_errors
def train(
    loss: str = typer.Option(None, "--loss", help=f"{', '.join(LOSSES)} [default: wgan-sb]"),
    preset: str = typer.Option("demo", "--preset", help="demo (fast on CPU) or paper"),
    config: Path = typer.Option(None, "--config", help="Training config YAML"),
    set_: list[str] = typer.Option(None, "--set", help="Override a field: key=value (dotted)"),
    iterations: int = typer.Option(None, "--iterations", min=1, help="Iterations to run now "
                                   "[default: the config's `iterations`, 200]"),
    max_hours: float = typer.Option(None, "--max-hours", min=0.0,
                                    help="Stop (after an iteration and its checkpoint) once the "
                                         "run's collect + update time reaches this [h]; a "
                                         "resume counts the run's earlier iterations too"),
    num_envs: int = typer.Option(None, "--envs", "--num-envs", min=1,
                                 help="Number of environments [default: the preset's, 256]"),
    seed: int = typer.Option(None, "--seed", help="Seed [default: 0]"),
    nproc: int = typer.Option(1, "--nproc", min=1, help="Data-parallel ranks on this machine "
                              "(torchrun --standalone; one per GPU, or gloo on CPU): each its "
                              "own --envs environments, the update averaged over all"),
    output: Path = typer.Option(Path("runs/run"), "-o", "--output",
                                help="Run folder (models/ holds the kept policies)"),
    resume: bool = flag(False, "--resume", help="Continue the run in --output"),
    init_from: Path = typer.Option(None, "--init-from", help="Start a new run from this run's "
                                   "networks (a common warm start; fresh counters, optimisers "
                                   "and envs; the actor follows a changed action mapping)"),
    index: Path = typer.Option(Path("data/processed/retarget/index.json"), "--index",
                               help="Dataset index of the retargeted clips"),
    robot: str = typer.Option(None, "--robot", help=ROBOT_HELP.replace("artifact", "index")),
    summary: Path = typer.Option(None, "--summary", help="Write the summary as JSON"),
    data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP),
) -> None:
    """Train a velocity-conditioned policy against the motion critic.

    Config precedence: defaults < --preset < --config < explicit flags < --set."""
    if nproc > 1 and "WORLD_SIZE" not in os.environ:
        _launch(nproc)  # does not return
    if int(os.environ.get("RANK", "0")) > 0:  # one rank speaks: rank 0
        console.quiet = err_console.quiet = True
    check_output(output, resume)  # a refusal before the config line and the progress bar
    over = parse_overrides(set_)
    flags: dict = {}
    if loss is not None:
        flags["critic"] = {"loss": loss}
    if seed is not None:
        flags["runner"] = {"seed": seed}
    if num_envs is not None:
        flags["env"] = {"num_envs": num_envs}
    cfg = resolve_config(preset, config, flags, over)
    iterations = iterations if iterations is not None else cfg.runner.iterations
    ref, cmd = cfg.env.reference, cfg.env.commands
    mix = ", ".join(f"{k} {v:g}" for k, v in (ref.label_probabilities or {}).items()) or \
        "the index's"
    if not resume:  # (a resumed run uses its stored config)
        console.print(f"[dim]{cfg.critic.loss}; reference mix: {mix} (by {ref.sampling}); "
                      f"commands: "
                      f"{cmd.mode}; gradient penalty on {cfg.critic.gp_space} features[/]")
    with Progress(TextColumn("[bold]train[/] it {task.completed}/{task.total}"), BarColumn(),
                  MofNCompleteColumn(), TextColumn("{task.fields[info]}"),
                  TimeRemainingColumn(), console=console) as bar:
        task = bar.add_task("train", total=iterations, info="")

        def show(m: dict) -> None:
            info = (f"{m['samples_per_s']:,.0f} samples/s | ep len {m['episode_length']:.0f} | "
                    f"r_vel {m.get('reward/vel_lin', 0):.2f} | r_style "
                    f"{m.get('reward/style_reward', 0):.2f} | critic acc "
                    f"{m.get('critic/accuracy', float('nan')):.2f}")
            bar.update(task, advance=1, info=info)
            if not console.is_terminal and m["iteration"] % 50 == 0:
                console.print(f"it {m['iteration']} | {info}")  # a log line when not on a tty

        res = run_train(output, cfg, resolve_robot(robot, data_dir) if robot else None, index,
                        iterations, resume, show, over if resume else None,
                        on_note=lambda n: err_console.print(f"[yellow]warning:[/] {n}"),
                        init_from=init_from, max_hours=max_hours)
    for n in res["notes"]:
        if n.startswith(("interrupted", "warm start", "time budget")):
            err_console.print(f"[yellow]{n}[/]")
    console.print(f"{res['iterations']} iterations, {res['samples']:,} samples; "
                  f"{res['samples_per_s_learning']:,.0f} samples/s collecting and updating (the "
                  f"bar's), {res['samples_per_s']:,.0f} samples/s over the {res['wall_s']:.0f} s "
                  f"wall clock (with checkpoint writes and warm-up); checkpoint "
                  f"{res['checkpoint']}")
    if summary:
        write_json(summary, res)


def _launch(nproc: int) -> None:
    """Run this same command under torchrun with `nproc` ranks (single node; for several
    nodes run torchrun yourself: docs/training.md) and exit with its status."""
    args = [a for i, a in enumerate(sys.argv[1:]) if not _is_nproc(sys.argv[1:], i)]
    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone",
           f"--nproc-per-node={nproc}", "-m", "hmimic", *args]
    raise typer.Exit(subprocess.call(cmd))


def _is_nproc(argv: list[str], i: int) -> bool:
    a = argv[i]
    return a == "--nproc" or a.startswith("--nproc=") or (i > 0 and argv[i - 1] == "--nproc")
