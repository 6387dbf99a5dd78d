"""Known BVH skeleton families and their default role -> joint maps (data/families.yaml)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import yaml


@dataclass(frozen=True)
class Family:
    name: str
    description: str
    signature: tuple[str, ...]
    roles: dict[str, str]

    def matches(self, joint_names: set[str]) -> bool:
        needed = set(self.signature) | set(self.roles.values())
        return needed <= joint_names


@lru_cache(maxsize=1)
def known_families() -> tuple[Family, ...]:
    raw = yaml.safe_load(resources.files("hmimic.data").joinpath("families.yaml").read_text())
    return tuple(Family(name, spec["description"], tuple(spec["signature"]), dict(spec["roles"]))
                 for name, spec in raw.items())


def detect_family(joint_names: list[str] | tuple[str, ...]) -> Family | None:
    """The first known family whose signature and role joints all exist, else None."""
    names = set(joint_names)
    return next((f for f in known_families() if f.matches(names)), None)
