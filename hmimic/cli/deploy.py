"""`hmimic deploy POLICY.onnx --layout policy.json --model robot.xml`: the standalone runner."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer
from rich.table import Table

from hmimic.cli._common import console, user_errors
from hmimic.deploy.runner import standard_setups
from hmimic.errors import ConfigError, InputFileError
from hmimic.io.artifacts import write_json


@user_errors
def deploy(policy: Path = typer.Argument(..., metavar="POLICY.onnx", help="Exported ONNX policy"),
           layout: Path = typer.Option(..., "--layout", help="Its policy.json"),
           model: Path = typer.Option(..., "--model",
                                      help="MuJoCo MJCF of the robot (hmimic robot export)"),
           setups: str = typer.Option("all", "--setup", help=(
               "Comma list of setup names, or all: " + ", ".join(
                   f"'{s.name}'" for s in standard_setups()))),
           seconds: float = typer.Option(10.0, "--seconds", min=0.1, help="Episode length"),
           speeds: str = typer.Option("0,0.5,1.0", "--speeds", help="Forward commands [m/s]"),
           seed: int = typer.Option(0, "--seed", help="Observation-noise seed"),
           summary: Path = typer.Option(None, "--summary", help="Write the results as JSON")
           ) -> None:
    """Run an exported policy under physics setups other than training's (sim-to-sim)."""
    from hmimic.deploy import runner as D

    for p in (policy, layout, model):
        if not p.is_file():
            raise InputFileError(p, "file not found")
    lay = D.load_layout(str(layout))
    if "initial_state" not in lay or "physics" not in lay:
        raise InputFileError(layout, "no initial_state/physics block: re-export with this "
                             "hmimic (hmimic export RUN)")
    chosen = D.standard_setups()
    if setups != "all":
        names = [s.strip() for s in setups.split(",")]
        unknown = [n for n in names if n not in {s.name for s in chosen}]
        if unknown:
            raise ConfigError(f"--setup: unknown {unknown[0]!r}; valid: "
                              + ", ".join(s.name for s in chosen))
        chosen = [s for s in chosen if s.name in names]
    cmds = np.array([[float(v), 0.0, 0.0] for v in speeds.split(",")])
    pol, xml = D.OnnxPolicy(str(policy)), model.read_text()
    rows = [D.run_episodes(pol, xml, lay, s, cmds, seconds, seed) for s in chosen]
    t = Table(title=f"deploy {policy.name}: {seconds:g} s episodes")
    for c in ("setup", "survival", "tracking error m/s", "speed x m/s"):
        t.add_column(c, justify="left" if c == "setup" else "right")
    for r in rows:
        t.add_row(r["setup"], f"{r['survival']:.2f}", f"{r['tracking_error_m_s']:.3f}",
                  " / ".join(f"{v:.2f}" for v in r["speed_x_m_s"]))
    console.print(t)
    if summary:
        write_json(summary, {"results": rows})
