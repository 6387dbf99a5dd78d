"""Helpers shared by stages: default files from the data directory and robot config."""

from __future__ import annotations

from pathlib import Path

from hmimic.io.datadir import default_robot_urdf, resolve_data_dir
from hmimic.robot.config import load_robot_config


def default_urdf(data_dir: Path | None, robot_config: str | None = None) -> Path:
    """The robot config's URDF inside the data directory (JAXON by default)."""
    cfg = load_robot_config(robot_config)
    if Path(cfg.urdf).is_absolute():
        return Path(cfg.urdf)
    return default_robot_urdf(resolve_data_dir(data_dir), cfg.urdf)


def robot_sibling(urdf: Path, relative_in_data: str | None) -> Path | None:
    """A file of the robot config (VRML, hulls) next to the given URDF, if it exists."""
    if relative_in_data is None:
        return None
    candidate = urdf.parent / Path(relative_in_data).name
    return candidate if candidate.exists() else None
