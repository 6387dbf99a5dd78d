"""`hmimic bench ...`: stage throughput next to the limit it is measured against."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, console, user_errors
from hmimic.io.artifacts import write_json
from hmimic.io.datadir import find_clips, resolve_data_dir
from hmimic.stages.bench import bench_bvh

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
