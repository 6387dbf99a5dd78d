"""Reader for the OpenHRP VRML main model (`*main.wrl`): joints, limits, rotor data, masses.

The URDF of JAXON lacks rotor inertias and gear ratios; the simulation takes the reflected rotor
inertia gear_ratio^2 * rotor_inertia as joint armature. This reader extracts only what hmimic
uses: per `Joint` node its type, axis, translation, limits, gearRatio and rotorInertia, and per
`Segment` node its mass, centre of mass and inertia, together with the joint it belongs to.
The files are read by `hmimic.io.robot_files` (also the convex hulls, `read_hull`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from hmimic.errors import InputFileError

_TOKEN = re.compile(r"[{}\[\],]|\"[^\"]*\"|[^\s{}\[\],]+")
_JOINT_FIELDS = ("jointType", "jointAxis", "translation", "rotation", "ulimit", "llimit",
                 "uvlimit", "lvlimit", "climit", "gearRatio", "rotorInertia", "jointId")
_SEGMENT_FIELDS = ("mass", "centerOfMass", "momentsOfInertia")


@dataclass
class VrmlJoint:
    name: str
    parent: str | None
    line: int
    fields: dict[str, list[str]] = field(default_factory=dict)

    def floats(self, key: str, default: list[float] | None = None) -> list[float]:
        if key not in self.fields:
            return list(default or [])
        return [float(v) for v in self.fields[key]]

    @property
    def gear_ratio(self) -> float:
        return self.floats("gearRatio", [1.0])[0]

    @property
    def rotor_inertia_kgm2(self) -> float:
        return self.floats("rotorInertia", [0.0])[0]

    @property
    def armature_kgm2(self) -> float:
        """Reflected rotor inertia gear_ratio^2 * rotor_inertia [kg m^2]."""
        return self.gear_ratio**2 * self.rotor_inertia_kgm2


@dataclass
class VrmlSegment:
    name: str
    joint: str  # the Joint node that moves this segment
    mass_kg: float
    com_m: tuple[float, ...]
    line: int


@dataclass
class VrmlModel:
    path: str
    joints: dict[str, VrmlJoint]
    segments: dict[str, VrmlSegment]

    @property
    def total_mass_kg(self) -> float:
        return float(sum(s.mass_kg for s in self.segments.values()))


def _tokens(text: str) -> list[tuple[str, int]]:
    out: list[tuple[str, int]] = []
    for ln, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        out.extend((m.group(0), ln) for m in _TOKEN.finditer(line))
    return out


def _read_value(toks: list[tuple[str, int]], i: int) -> tuple[list[str], int]:
    """Read a field value: a bracketed list or the run of plain tokens on the same line."""
    if toks[i][0] == "[":
        vals = []
        i += 1
        while toks[i][0] != "]":
            if toks[i][0] != ",":
                vals.append(toks[i][0].strip('"'))
            i += 1
        return vals, i + 1
    line = toks[i][1]
    vals = []
    while i < len(toks) and toks[i][1] == line and toks[i][0] not in "{}[],":
        vals.append(toks[i][0].strip('"'))
        i += 1
    return vals, i


def parse_vrml_model(text: str, path: str = "<string>") -> VrmlModel:
    """Parse the Joint/Segment tree of an OpenHRP VRML main model."""
    toks = _tokens(text)
    joints: dict[str, VrmlJoint] = {}
    segments: dict[str, VrmlSegment] = {}
    stack: list[tuple[str, str]] = []  # (kind, name) per open brace
    i = 0
    try:
        while i < len(toks):
            t, ln = toks[i]
            if t == "DEF" and i + 3 < len(toks) and toks[i + 2][0] in ("Joint", "Segment"):
                name, kind = toks[i + 1][0], toks[i + 2][0]
                cur_joint = next((n for k, n in reversed(stack) if k == "Joint"), None)
                i = _parse_node(toks, i + 3, kind, name, cur_joint, ln, joints, segments, stack)
                continue
            if t == "{":
                stack.append(("other", ""))
            elif t == "}":
                if not stack:
                    raise InputFileError(path, "unbalanced '}'", ln)
                stack.pop()
            i += 1
    except IndexError:
        raise InputFileError(path, "unexpected end of file", toks[-1][1] if toks else 1) from None
    except ValueError as e:
        raise InputFileError(path, f"bad number ({e})", toks[min(i, len(toks) - 1)][1]) from None
    if not joints:
        raise InputFileError(path, "no 'DEF name Joint' nodes found: not an OpenHRP main model")
    return VrmlModel(path, joints, segments)


def _parse_node(toks, i, kind, name, cur_joint, ln, joints, segments, stack) -> int:
    if toks[i][0] != "{":
        raise InputFileError("<vrml>", f"expected '{{' after DEF {name} {kind}", toks[i][1])
    stack.append((kind, name))
    wanted = _JOINT_FIELDS if kind == "Joint" else _SEGMENT_FIELDS
    fields: dict[str, list[str]] = {}
    i += 1
    # Read this node's own fields (those at its own brace depth) until 'children'.
    while i < len(toks) and toks[i][0] != "}" and toks[i][0] != "children":
        key = toks[i][0]
        if key in wanted:
            fields[key], i = _read_value(toks, i + 1)
        else:
            i += 1
    if kind == "Joint":
        joints[name] = VrmlJoint(name, cur_joint, ln, fields)
    else:
        com = tuple(float(v) for v in fields.get("centerOfMass", ["0", "0", "0"]))
        segments[name] = VrmlSegment(name, cur_joint or "", float(fields.get("mass", ["0"])[0]),
                                     com, ln)
    return i
