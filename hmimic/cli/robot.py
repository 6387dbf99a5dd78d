"""`hmimic robot info`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer
from rich.table import Table

from hmimic.cli._common import DATA_DIR_HELP, console, user_errors
from hmimic.stages.common import default_urdf
from hmimic.stages.robot import robot_info

app = typer.Typer(help="Inspect robot descriptions.", no_args_is_help=True)


@app.command("info")
@user_errors
def info(urdf: Path = typer.Argument(None, help="Robot URDF (default: JAXON in the data dir)"),
         robot_config: Path = typer.Option(None, "--robot-config", help="Robot config YAML"),
         data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Actuated joints with limits, rotor armature (VRML) and masses."""
    cfg_path = str(robot_config) if robot_config else None
    res = robot_info(urdf or default_urdf(data_dir, cfg_path), cfg_path)
    r = res.robot
    t = Table(title=f"{r.config.name}: {r.num_actuated} actuated joints, "
              f"{r.total_mass_kg:.1f} kg (URDF)")
    for col in ("joint", "lower rad", "upper rad", "vel rad/s", "effort Nm", "armature kg m2"):
        t.add_column(col, justify="left" if col == "joint" else "right")
    for i, name in enumerate(r.actuated_joints):
        vj = res.vrml.joints.get(name) if res.vrml else None
        arm = vj.armature_kgm2 if vj else np.nan
        t.add_row(name, f"{r.q_lower[i]:.3f}", f"{r.q_upper[i]:.3f}", f"{r.v_max[i]:.1f}",
                  f"{r.effort_max[i]:.1f}", f"{arm:.3f}")
    console.print(t)
    if res.vrml:
        console.print(f"VRML main model mass {res.vrml.total_mass_kg:.1f} kg "
                      f"(URDF {r.total_mass_kg:.1f} kg, used)")


@app.command("export")
@user_errors
def export(urdf: Path = typer.Argument(None, help="Robot URDF (default: JAXON in the data dir)"),
           output: Path = typer.Option(Path("jaxon.xml"), "-o", "--output", help="MJCF file"),
           data_dir: Path = typer.Option(None, "--data-dir", help=DATA_DIR_HELP)) -> None:
    """Write the MuJoCo model (MJCF) hmimic simulates, for MuJoCo's viewer."""
    from hmimic.sim.config import SimConfig
    from hmimic.stages.sim import export_mjcf

    out = export_mjcf(urdf or default_urdf(data_dir), output, SimConfig())
    console.print(f"wrote {out} (open it with: python -m mujoco.viewer --mjcf {out})")
