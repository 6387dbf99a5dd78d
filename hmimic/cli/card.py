"""`hmimic card RUN [--evaluation REPORT ...] [--notes FILE]`."""

from __future__ import annotations

from pathlib import Path

import typer

from hmimic.cli._common import console, user_errors
from hmimic.stages.card import write_card


@user_errors
def card(run: Path = typer.Argument(..., metavar="RUN", help="Run folder (or its checkpoint.pt)"),
         evaluation: list[Path] = typer.Option(
             None, "--evaluation", "-e",
             help="An `hmimic evaluate -o` folder (or its summary.json) to record in the run's "
                  "evaluation/ folder and the card; repeatable"),
         notes: Path = typer.Option(None, "--notes",
                                    help="Markdown for the card's notes section")) -> None:
    """The run's MODEL_CARD.md and learning_curve.png: metrics, lineage of warm starts, and
    every evaluation recorded in its evaluation/ folder (measured from the physics)."""
    out = write_card(run, notes, list(evaluation or []))
    console.print(f"model card: {out}")
