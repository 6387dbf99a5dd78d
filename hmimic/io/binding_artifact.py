"""The binding artifact (`*.binding.json`, schema hmimic.binding v1): serialise and load."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from hmimic.errors import InputFileError
from hmimic.io.artifacts import SCHEMAS, read_json_artifact
from hmimic.skeleton.binding import Binding, Bone, EndEffector, KeyJoint

SCHEMA = "hmimic.binding"


def binding_to_dict(b: Binding) -> dict[str, Any]:
    return {
        "key_joints": [{"source": k.source, "robot": k.robot, "role": k.role, "parent": k.parent}
                       for k in b.key_joints],
        "bones": [{"name": x.name, "parent": x.parent, "child": x.child,
                   "source_length_m": x.source_length_m, "robot_length_m": x.robot_length_m,
                   "ratio": x.ratio, "carrier": x.carrier,
                   "align_rot": x.align_rot.tolist()} for x in b.bones],
        "end_effectors": [{"name": e.name, "source": e.source, "robot_frame": e.robot_frame,
                           "anchor": e.anchor, "rot_offset": e.rot_offset.tolist(),
                           "offset_m": e.offset_m.tolist()} for e in b.end_effectors],
        "facing_rot": b.facing_rot.tolist(),
        "leg_ratio": b.leg_ratio,
    }


def binding_from_dict(d: dict[str, Any]) -> Binding:
    return Binding(
        key_joints=tuple(KeyJoint(k["source"], k["robot"], k["role"], k["parent"])
                         for k in d["key_joints"]),
        bones=tuple(Bone(x["name"], x["parent"], x["child"], x["source_length_m"],
                         x["robot_length_m"], x["ratio"], x["carrier"],
                         np.asarray(x["align_rot"])) for x in d["bones"]),
        end_effectors=tuple(EndEffector(e["name"], e["source"], e["robot_frame"], e["anchor"],
                                        np.asarray(e["rot_offset"]), np.asarray(e["offset_m"]))
                            for e in d["end_effectors"]),
        facing_rot=np.asarray(d["facing_rot"]),
        leg_ratio=float(d["leg_ratio"]),
    )


def make_binding_artifact(binding: Binding, meta: dict[str, Any], source: dict[str, Any],
                          robot: dict[str, Any]) -> dict[str, Any]:
    return {"schema": {"name": SCHEMA, "version": SCHEMAS[SCHEMA]}, "meta": meta,
            "source": source, "robot": robot, "binding": binding_to_dict(binding)}


Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Mat3 = Annotated[list[Vec3], Field(min_length=3, max_length=3)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class _KeyJoint(_Strict):
    source: str
    robot: str
    role: str | None
    parent: int


class _Bone(_Strict):
    name: str
    parent: int
    child: int
    source_length_m: float
    robot_length_m: float
    ratio: float
    carrier: str
    align_rot: Mat3


class _EndEffector(_Strict):
    name: str
    source: str
    robot_frame: str
    anchor: int
    rot_offset: Mat3
    offset_m: Vec3


class _Binding(_Strict):
    key_joints: list[_KeyJoint] = Field(min_length=2)
    bones: list[_Bone]
    end_effectors: list[_EndEffector]
    facing_rot: Mat3
    leg_ratio: float


class _Source(BaseModel):
    model_config = ConfigDict(extra="allow", strict=True)
    unit: Literal["m", "cm", "inch", "cmu"] | None = None
    up: Literal["y", "z"] = "y"


class _Robot(BaseModel):
    model_config = ConfigDict(extra="allow", strict=True)
    record: dict[str, Any] | None = None


class _Artifact(_Strict):
    schema_: dict[str, Any] = Field(alias="schema")
    meta: dict[str, Any]
    source: _Source
    robot: _Robot
    binding: _Binding


def _loc(loc: tuple[Any, ...]) -> str:
    out = ""
    for x in loc:
        out += f"[{x}]" if isinstance(x, int) else (f".{x}" if out else str(x))
    return out


def check_binding_artifact(art: dict[str, Any], path: str | Path) -> None:
    """Field names, types and indices of a binding artifact; errors name the field."""
    try:
        _Artifact.model_validate(art)
    except ValidationError as e:
        err = e.errors()[0]
        raise InputFileError(path, f"field {_loc(err['loc'])!r}: {err['msg']}") from None
    b = art["binding"]
    n = len(b["key_joints"])
    refs = [(f"binding.key_joints[{i}].parent", k["parent"], -1)
            for i, k in enumerate(b["key_joints"])]
    refs += [(f"binding.bones[{i}].{f}", x[f], 0) for i, x in enumerate(b["bones"])
             for f in ("parent", "child")]
    refs += [(f"binding.end_effectors[{i}].anchor", e["anchor"], 0)
             for i, e in enumerate(b["end_effectors"])]
    for field, value, lowest in refs:
        if not lowest <= value < n:
            raise InputFileError(path, f"field {field!r}: {value} is not a key joint index "
                                 f"({lowest} to {n - 1})")


def load_binding(path: str | Path) -> tuple[Binding, dict[str, Any]]:
    """Read a binding artifact; returns the binding and the whole artifact dict."""
    art = read_json_artifact(path, SCHEMA)
    check_binding_artifact(art, path)
    return binding_from_dict(art["binding"]), art
