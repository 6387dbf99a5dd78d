"""`hmimic data list|fetch`."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, SUMMARY_HELP, console, user_errors
from hmimic.io.artifacts import write_json
from hmimic.stages import data as stage

app = typer.Typer(help="List or download the default data (mocap clips, robot models).",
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
