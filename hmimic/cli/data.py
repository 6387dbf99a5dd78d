"""`hmimic data list|fetch|feasibility`."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, SUMMARY_HELP, console, user_errors
from hmimic.io.artifacts import write_json
from hmimic.stages import data as stage

app = typer.Typer(rich_markup_mode=None,
                  help="List or download the default data (mocap clips, robot models).",
                  no_args_is_help=True)


@app.command("list")
@user_errors
def list_(summary: Path = typer.Option(None, "--summary", help=SUMMARY_HELP),
          data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Print the clips and robots found, with their licences."""
    root, entries = stage.list_entries(data_dir)
    if summary:
        write_json(summary, {"data_dir": str(root), "entries": [
            {"kind": e.kind, "file": str(e.path.relative_to(root)), "licence": e.licence}
            for e in entries]})
    table = Table(title=f"data in {root}")
    for col in ("kind", "file", "licence"):
        table.add_column(col, overflow="fold")
    for e in entries:
        table.add_row(e.kind, str(e.path.relative_to(root)), e.licence or "-")
    console.print(table)
    if not entries:
        console.print("no clips or robots found; run 'hmimic data fetch'")


@app.command("fetch")
@user_errors
def fetch(dest: Path = typer.Option(Path("data/raw"), "--dest", help="Folder to fill"),
          mirror: str = typer.Option(None, "--mirror",
                                     help="Base URL of a copy laid out like the data directory"),
          summary: Path = typer.Option(None, "--summary", help=SUMMARY_HELP),
          ) -> None:
    """Download the default clips and JAXON files from their pinned public origins."""
    with console.status("fetching") as status:
        outcomes = stage.fetch(dest, mirror, lambda o: status.update(f"{o.status}: {o.dest}"))
    n_new = sum(o.status == "downloaded" for o in outcomes)
    console.print(f"{len(outcomes)} files verified in {dest} ({n_new} downloaded, "
                  f"{len(outcomes) - n_new} already present)")
    if summary:
        write_json(summary, {"dest": str(dest), "files": [
            {"file": str(o.dest), "status": o.status} for o in outcomes]})


@app.command("feasibility")
@user_errors
def feasibility(index: Path = typer.Option(Path("data/processed/retarget/index.json"), "--index",
                                           help="Dataset index (hmimic retarget's output)"),
                output: Path = typer.Option(Path("reports/feasibility"), "-o", "--output",
                                            help="Report folder"),
                labels: str = typer.Option("walk,run", "--labels",
                                           help="Comma-separated motion labels to analyse"),
                summary: Path = typer.Option(None, "--summary", help=SUMMARY_HELP)) -> None:
    """What each clip asks of the motors: inverse dynamics with the soles carrying the base;
    per joint the 95th percentile of torque / effort and speed / velocity limit."""
    from hmimic.stages import feasibility as feas

    chosen = tuple(x.strip() for x in labels.split(",") if x.strip())
    with console.status("inverse dynamics") as status:
        res = feas.run_feasibility(index, output, chosen,
                                   lambda r: status.update(f"inverse dynamics: {r['clip']}"))
    table = Table(title=f"motor demand, 95th percentile ({output})")
    for col in ("clip", "label", "m/s", "torque/effort (joint)", "speed/limit (joint)",
                "beyond DC envelope", "residual [BW]"):
        table.add_column(col)
    for r in res["clips"]:
        table.add_row(r["clip"], r["label"], f"{r['speed_m_s']:.2f}",
                      f"{r['torque_p95_max_ratio']:.2f} ({r['torque_worst_joint']})",
                      f"{r['speed_p95_max_ratio']:.2f} ({r['speed_worst_joint']})",
                      f"{r['frames_beyond_dc_envelope']:.0%}", f"{r['residual_force_rms_bw']:.2f}")
    console.print(table)
    if summary:
        write_json(summary, res)
