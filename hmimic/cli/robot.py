"""`hmimic robot info`."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, SUMMARY_HELP, console, one_robot, user_errors
from hmimic.io.artifacts import write_json
from hmimic.stages._robot import ROBOT_HELP_NO_INPUT, resolve_robot
from hmimic.stages.robot import robot_info

app = typer.Typer(rich_markup_mode=None, help="Inspect robot descriptions.", no_args_is_help=True)


@app.command("info")
@user_errors
def info(robot_arg: str = typer.Argument(None, metavar="ROBOT",
                                            help=ROBOT_HELP_NO_INPUT),
         robot: str = typer.Option(None, "--robot", help="Same as ROBOT"),
         summary: Path = typer.Option(None, "--summary", help=SUMMARY_HELP),
         data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Actuated joints with limits and gains, rotor armature, masses, observation sizes."""
    res = robot_info(resolve_robot(one_robot(robot_arg, robot), data_dir))
    r = res.robot
    if summary:
        write_json(summary, {
            "robot": r.config.name, "model": str(r.urdf_path), "total_mass_kg": r.total_mass_kg,
            "observation_dim": res.observation_dim, "style_dim": res.style_dim,
            "joints": [{"name": n, "lower_rad": float(r.q_lower[i]),
                        "upper_rad": float(r.q_upper[i]), "velocity_rad_s": float(r.v_max[i]),
                        "effort_nm": float(r.effort_max[i]),
                        "armature_kgm2": float(res.armature_kgm2[i])}
                       for i, n in enumerate(r.actuated_joints)], "feet": list(res.feet)})
    t = Table(title=f"{r.config.name}: {r.num_actuated} actuated joints, "
              f"{r.total_mass_kg:.1f} kg ({Path(r.urdf_path).name})")
    for col in ("joint", "lower rad", "upper rad", "vel rad/s", "effort Nm", "kp Nm/rad",
                "kd Nms/rad", "armature kg m2"):
        t.add_column(col, justify="left" if col == "joint" else "right")
    for i, name in enumerate(r.actuated_joints):
        g = r.config.actuator_for(name) if r.config.actuators else None
        t.add_row(name, f"{r.q_lower[i]:.3f}", f"{r.q_upper[i]:.3f}", f"{r.v_max[i]:.1f}",
                  f"{r.effort_max[i]:.1f}", f"{g.kp:.4g}" if g else "-",
                  f"{g.kd:.4g}" if g else "-", f"{res.armature_kgm2[i]:.4f}")
    console.print(t)
    console.print(f"observation {res.observation_dim}-d, style feature {res.style_dim}-d; "
                  f"armature from the {res.rotor_source}")
    for line in res.feet:
        console.print(f"foot: {line}")
    if res.rotor_mass_kg is not None:
        console.print(f"VRML main model mass {res.rotor_mass_kg:.1f} kg "
                      f"(model file {r.total_mass_kg:.1f} kg, used)")


@app.command("export")
@user_errors
def export(robot_arg: str = typer.Argument(None, metavar="ROBOT",
                                            help=ROBOT_HELP_NO_INPUT),
           robot: str = typer.Option(None, "--robot", help="Same as ROBOT"),
           output: Path = typer.Option(None, "-o", "--output",
                                       help="MJCF file [default: ROBOT_NAME.xml]"),
           summary: Path = typer.Option(None, "--summary", help=SUMMARY_HELP),
           data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Write the MuJoCo model (MJCF) hmimic simulates, for MuJoCo's viewer."""
    from hmimic.sim.config import SimConfig
    from hmimic.stages.sim import export_mjcf

    ref = resolve_robot(one_robot(robot_arg, robot), data_dir)
    out = export_mjcf(ref, output or Path(f"{ref.spec.name.lower()}.xml"), SimConfig())
    console.print(f"wrote {out} (open it with: python -m mujoco.viewer --mjcf {out})")
    if summary:
        write_json(summary, {"mjcf": str(out), "robot": ref.spec.name})
