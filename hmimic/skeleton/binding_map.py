"""Key-joint maps: the default (family roles joined with robot roles) and user YAML maps.

A user map (`--binding MAP.yaml`):

    mode: replace            # or 'extend': start from the family default and override
    key_joints:              # [source joint, robot frame] or {source, robot, role}
      - [Hips, BODY]
      - {source: LeftUpLeg, robot: LLEG_JOINT2, role: l_hip}
    end_effectors:           # optional; default: the robot config's end effectors
      - {name: l_wrist, source: LeftHand, robot: LARM_LINK7}
"""

from __future__ import annotations

from typing import Any

from hmimic.errors import ConfigError
from hmimic.skeleton.families import Family, detect_family

Pair = tuple[str, str, str | None]
Effector = tuple[str, str, str]


def default_map(family: Family, robot_roles: dict[str, str],
                robot_effectors: dict[str, str]) -> tuple[list[Pair], list[Effector]]:
    pairs: list[Pair] = [(family.roles[r], f, r) for r, f in robot_roles.items()
                         if r in family.roles]
    effs = [(r, family.roles[r], f) for r, f in robot_effectors.items() if r in family.roles]
    return pairs, effs


def _names(values: list[Any], where: str) -> list[str]:
    for v in values:
        if not isinstance(v, str) or not v:
            raise ConfigError(f"{where}: expected joint and frame names (strings), got {v!r}")
    return values


def _pair(item: Any, where: str) -> Pair:
    if isinstance(item, list | tuple) and len(item) in (2, 3):
        s, r, role = (*item, None)[:3]
    elif isinstance(item, dict) and {"source", "robot"} <= set(item):
        extra = set(item) - {"source", "robot", "role"}
        if extra:
            raise ConfigError(f"{where}: unknown field {sorted(extra)[0]!r}")
        s, r, role = item["source"], item["robot"], item.get("role")
    else:
        raise ConfigError(f"{where}: expected [source, robot] or {{source, robot, role}}, "
                          f"got {item!r}")
    _names([s, r] + ([role] if role not in (None, "") else []), where)
    return (s, r, role or None)


def _effector(item: Any, where: str) -> Effector:
    if isinstance(item, dict) and {"name", "source", "robot"} == set(item):
        n, s, r = _names([item["name"], item["source"], item["robot"]], where)
        return (n, s, r)
    raise ConfigError(f"{where}: expected {{name, source, robot}}, got {item!r}")


def parse_user_map(raw: Any, p: str) -> dict[str, Any]:
    """Validate a user binding map (the YAML's mapping; `p` names its file in errors) into
    {mode, key_joints, end_effectors}."""
    if not isinstance(raw, dict):
        raise ConfigError(f"{p}: expected a mapping with 'key_joints'")
    if isinstance(raw.get("schema"), dict) and raw["schema"].get("name") == "hmimic.binding":
        raise ConfigError(f"{p}: a binding artifact (JSON, for retarget --binding); bind "
                          "--map takes a key-joint map YAML (key_joints, end_effectors)")
    unknown = set(raw) - {"mode", "key_joints", "end_effectors"}
    if unknown:
        raise ConfigError(f"{p}: unknown field {sorted(unknown)[0]!r} "
                          "(valid: mode, key_joints, end_effectors)")
    mode = raw.get("mode", "replace")
    if mode not in ("replace", "extend"):
        raise ConfigError(f"{p}: field 'mode' must be 'replace' or 'extend', got {mode!r}")
    kj = raw.get("key_joints") or []
    if not isinstance(kj, list) or (mode == "replace" and not kj):
        raise ConfigError(f"{p}: field 'key_joints' must be a non-empty list")
    pairs = [_pair(it, f"{p}: key_joints[{i}]") for i, it in enumerate(kj)]
    effs = raw.get("end_effectors")
    if effs is not None and not isinstance(effs, list):
        raise ConfigError(f"{p}: field 'end_effectors' must be a list")
    eff_list = None if effs is None else [
        _effector(it, f"{p}: end_effectors[{i}]") for i, it in enumerate(effs)]
    return {"mode": mode, "key_joints": pairs, "end_effectors": eff_list}


def merge_maps(default_pairs: list[Pair], default_effs: list[Effector],
               user: dict[str, Any]) -> tuple[list[Pair], list[Effector]]:
    """Apply a user map to the default one ('replace' or 'extend')."""
    if user["mode"] == "replace":
        pairs = list(user["key_joints"])
    else:
        pairs = list(default_pairs)
        for s, r, role in user["key_joints"]:
            pairs = [p for p in pairs if p[0] != s and p[1] != r and (role is None or p[2] != role)]
            pairs.append((s, r, role))
    effs = default_effs if user["end_effectors"] is None else user["end_effectors"]
    sources = {p[0] for p in pairs}
    if user["end_effectors"] is None:
        effs = [e for e in effs if e[1] in sources]
    return pairs, effs


def resolve_map(joint_names: tuple[str, ...] | list[str], families: tuple[Family, ...],
                robot_roles: dict[str, str], robot_effectors: dict[str, str],
                user: dict[str, Any] | None, source: str
                ) -> tuple[Family | None, list[Pair], list[Effector]]:
    """The key-joint pairs and end effectors of a skeleton: its family's default map joined with
    the robot's roles, changed by a user map ('extend'), or the user map alone ('replace')."""
    family = detect_family(joint_names, families)
    if user is None or user["mode"] == "extend":
        if family is None:
            fams = ", ".join(f.name for f in families)
            raise ConfigError(f"{source}: the skeleton matches no known family ({fams}); pass "
                              "--binding MAP.yaml with key_joints [source joint, robot frame]")
        pairs, effs = default_map(family, robot_roles, robot_effectors)
        if user is not None:
            pairs, effs = merge_maps(pairs, effs, user)
        return family, pairs, effs
    return family, *merge_maps([], [], user)
