"""`hmimic bind SKELETON.bvh [ROBOT]`: primitive-skeleton binding."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, console, flag, one_robot, parse_overrides, user_errors
from hmimic.stages._config import resolve
from hmimic.stages._robot import ROBOT_HELP, resolve_robot
from hmimic.stages.bind import BindConfig, BindResult, run_bind


@user_errors
def bind(
    skeleton: Path = typer.Argument(..., metavar="SKELETON.bvh",
                                    help="BVH file of the human skeleton"),
    robot_arg: str = typer.Argument(None, metavar="ROBOT", help=ROBOT_HELP),
    output: Path = typer.Option(
        None, "-o", "--output",
        help="Binding artifact (default data/processed/bindings/NAME.binding.json)"),
    binding: Path = typer.Option(None, "--map", "--binding", help="Key-joint map YAML: replaces "
                                 "or extends the family's (--binding: its old name)"),
    summary: Path = typer.Option(None, "--summary", help="Write a JSON summary for scripts"),
    unit: str = typer.Option(None, "--unit", help="BVH unit: m, cm, inch or cmu (default: detect)"),
    up: str = typer.Option(None, "--up", help="Up axis of the BVH file: y or z [default: y]"),
    robot: str = typer.Option(None, "--robot", help="Same as ROBOT"),
    plot: bool = flag(None, "--plot/--no-plot", help="Write a PNG beside the artifact "
                              "[default: plot]"),
    config: Path = typer.Option(None, "--config", help="Bind config YAML (unit, up, plot, "
                                "binding_map)"),
    set_: list[str] = typer.Option(None, "--set", help="Override a config field: key=value"),
    data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP),
) -> None:
    """Bind a BVH skeleton to the robot: key joints, bone-length ratios, end effectors.

    Config precedence: defaults < --config < explicit flags < --set."""
    cfg = resolve(BindConfig, config_file=config, sets=parse_overrides(set_),
                  flags={"unit": unit, "up": up, "plot": plot,
                         "binding_map": str(binding) if binding else None}, source="bind config")
    out = output or Path("data/processed/bindings") / f"{skeleton.stem}.binding.json"
    res = run_bind(skeleton, resolve_robot(one_robot(robot_arg, robot), data_dir), out, cfg,
                   summary)
    print_binding(res, skeleton.name)


def print_binding(res: BindResult, title: str) -> None:
    keys = res.binding.key_joints
    detected = ", detected" if res.unit.detected else ""
    table = Table(title=f"{title}: family {res.family or 'custom map'}, unit {res.unit.unit} "
                  f"({res.unit.metres_per_unit:.5g} m){detected}")
    for col in ("bone", "source joint", "robot frame", "source m", "robot m", "s_k"):
        table.add_column(col, justify="right" if col[-1] in "mk" else "left")
    for b in res.binding.bones:
        c = keys[b.child]
        table.add_row(b.name, c.source, c.robot, f"{b.source_length_m:.3f}",
                      f"{b.robot_length_m:.3f}", f"{b.ratio:.3f}")
    console.print(table)
    effs = ", ".join(f"{e.name} ({e.source} -> {e.robot_frame})" for e in res.binding.end_effectors)
    console.print(f"end effectors: {effs}")
    console.print(f"leg ratio {res.binding.leg_ratio:.3f}; wrote {res.output}"
                  + (f" and {res.png}" if res.png else ""))
