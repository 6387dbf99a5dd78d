"""BVH skeleton families and their default role -> joint maps (the bundled ones:
hmimic/data/families.yaml, read by the stage layer)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Family:
    name: str
    description: str
    signature: tuple[str, ...]
    roles: dict[str, str]

    def matches(self, joint_names: set[str]) -> bool:
        needed = set(self.signature) | set(self.roles.values())
        return needed <= joint_names


def families_from_mapping(raw: dict[str, Any]) -> tuple[Family, ...]:
    """Families from families.yaml's mapping: name -> {description, signature, roles}."""
    return tuple(Family(name, spec["description"], tuple(spec["signature"]), dict(spec["roles"]))
                 for name, spec in raw.items())


def detect_family(joint_names: list[str] | tuple[str, ...],
                  families: tuple[Family, ...]) -> Family | None:
    """The first family whose signature and role joints all exist, else None."""
    names = set(joint_names)
    return next((f for f in families if f.matches(names)), None)
