"""The two trees a binding joins (source skeleton, robot frames) and the binding of a skeleton
to a robot from the family maps, as plain functions of loaded objects."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from hmimic.errors import ConfigError, UnknownNameError
from hmimic.skeleton.binding import Binding, TreeSide, build_binding
from hmimic.skeleton.binding_map import resolve_map
from hmimic.skeleton.families import Family
from hmimic.skeleton.tree import Skeleton


class RobotFrames(Protocol):
    """What binding needs of a robot (hmimic.robot.model.RobotModel has it)."""

    nominal_q: np.ndarray

    @property
    def frame_names(self) -> list[str]: ...

    def frame_poses(self, q_act: np.ndarray, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
        ...

    def frame_ancestors(self, name: str) -> list[str]: ...


def source_side(skel: Skeleton) -> TreeSide:
    rest = skel.rest_positions_m()
    names = skel.names
    return TreeSide("source", names, {n: rest[i] for i, n in enumerate(names)},
                    {n: np.eye(3) for n in names},
                    {n: tuple(names[a] for a in skel.ancestors(i)) for i, n in enumerate(names)})


def robot_side(robot: RobotFrames) -> TreeSide:
    names = tuple(robot.frame_names)
    rot, pos = robot.frame_poses(robot.nominal_q, list(names))
    return TreeSide("robot", names, {n: pos[i] for i, n in enumerate(names)},
                    {n: rot[i] for i, n in enumerate(names)},
                    {n: tuple(robot.frame_ancestors(n)) for n in names})


def bind_skeleton(skel: Skeleton, robot: RobotFrames, roles: dict[str, str],
                  effectors: dict[str, str], families: tuple[Family, ...],
                  user_map: dict[str, Any] | None, source: str,
                  joint_lines: dict[str, int] | None = None, map_source: str | None = None
                  ) -> tuple[Family | None, Binding, TreeSide, TreeSide]:
    """The binding of `skel` to `robot` (roles and effectors from the robot spec). Errors name
    `source` (the skeleton's file; with the joint's line from `joint_lines` where one joint is
    at fault), or `map_source` (the user map) for names the map chose."""
    family, pairs, effs = resolve_map(skel.names, families, roles, effectors, user_map, source)
    src, rob = source_side(skel), robot_side(robot)
    try:
        return family, build_binding(pairs, effs, src, rob), src, rob
    except UnknownNameError as e:
        where = map_source if map_source and user_map is not None else source
        raise UnknownNameError(e.kind, e.name, e.valid, f"{where}: {e.where}") from None
    except ConfigError as e:
        line = (joint_lines or {}).get(getattr(e, "joint", None) or "")
        raise ConfigError(f"{source}{f':{line}' if line else ''}: {e}") from None
