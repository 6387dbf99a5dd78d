"""The binding artifact (`*.binding.json`, schema hmimic.binding v1): serialise and load."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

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


def load_binding(path: str | Path) -> tuple[Binding, dict[str, Any]]:
    """Read a binding artifact; returns the binding and the whole artifact dict."""
    art = read_json_artifact(path, SCHEMA)
    return binding_from_dict(art["binding"]), art
