"""Malformed YAML and JSON inputs: binding maps (bind --map), binding artifacts (retarget
--binding), stage configs (--config of bind, retarget, train), clip manifests (retarget
--manifest)."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tests.corpus.base import Base
from tests.corpus.case import ANY_LINE, GARBAGE, Built, Case, write

MAP = "key_joints:\n  - [Hips, BODY]\n  - [LeftUpLeg, LLEG_JOINT2]\n  - [LeftLeg, LLEG_JOINT3]\n"


def _text(name: str, content: str | bytes, line: int | None = None, field: str | None = None,
          extra: tuple[str, ...] = ()) -> Callable[[Base, Path], Built]:
    return lambda base, folder: Built(write(folder, name, content), line=line, field=field,
                                      extra=extra)


def _artifact(edit: Callable[[dict[str, Any]], None], field: str | None) -> Callable:
    """The valid JAXON binding artifact, edited."""
    def build(base: Base, folder: Path) -> Built:
        art = json.loads(base.binding.read_text())
        edit(art)
        return Built(write(folder, "walk.binding.json", json.dumps(art, indent=1)), field=field)
    return build


def _other_robot(base: Base, folder: Path) -> Built:
    """A binding made for G1 given to `retarget --robot jaxon`."""
    p = write(folder, "walk_g1.binding.json", base.binding_g1.read_text())
    return Built(p, field="unitree_g1", extra=("--robot", "jaxon"))


def _set(path: str, value: Any) -> Callable[[dict[str, Any]], None]:
    """Set (or, for value DELETE, remove) a dotted path; integers index lists."""
    def edit(d: dict[str, Any]) -> None:
        *head, last = [int(k) if k.isdigit() else k for k in path.split(".")]
        node: Any = d
        for k in head:
            node = node[k]
        if value is DELETE:
            del node[last]
        else:
            node[last] = copy.deepcopy(value)
    return edit


DELETE = object()


def map_cases() -> list[Case]:
    s = ("bind",)
    return [
        Case("map_unknown_key", "map", s, _text("map.yaml", MAP + "colour: red\n",
                                                field="colour")),
        Case("map_wrong_type", "map", s, _text("map.yaml", "key_joints: Hips\n",
                                               field="key_joints")),
        Case("map_wrong_item_type", "map", s, _text(
            "map.yaml", "key_joints:\n  - [Hips, BODY]\n  - [LeftUpLeg, 3]\n",
            field="key_joints[1]")),
        Case("map_bad_mode", "map", s, _text("map.yaml", "mode: merge\n" + MAP, field="mode")),
        Case("map_not_yaml", "map", s, _text("map.yaml", MAP + "  - [LeftFoot, LLEG\n",
                                             line=ANY_LINE)),
        Case("map_not_mapping", "map", s, _text("map.yaml", "- Hips\n- BODY\n",
                                                field="key_joints")),
        Case("map_unknown_joint", "map", s, _text(
            "map.yaml", MAP.replace("LeftLeg,", "LeftKnee,"), field="LeftKnee")),
        Case("map_binary_garbage", "map", s, _text("map.yaml", GARBAGE)),
        Case("map_json_artifact", "map", s, lambda base, folder: Built(
            write(folder, "map.yaml", base.binding.read_text()), field="binding artifact")),
    ]


def binding_cases() -> list[Case]:
    s = ("retarget",)
    return [
        Case("binding_not_json", "binding", s, _text("b.binding.json", '{"schema": {"name"',
                                                     line=1)),
        Case("binding_yaml_map", "binding", s, _text("b.binding.json", MAP, line=1)),
        Case("binding_binary_garbage", "binding", s, _text("b.binding.json", GARBAGE)),
        Case("binding_not_mapping", "binding", s, _text("b.binding.json", "[1, 2]\n",
                                                        field="schema")),
        Case("binding_unknown_key", "binding", s, _artifact(_set("colour", "red"), "colour")),
        Case("binding_unknown_nested_key", "binding", s, _artifact(
            _set("binding.key_joints.0.weight", 1.0), "binding.key_joints[0].weight")),
        Case("binding_wrong_type", "binding", s, _artifact(
            _set("binding.bones.0.ratio", "big"), "binding.bones[0].ratio")),
        Case("binding_wrong_shape", "binding", s, _artifact(
            _set("binding.facing_rot", [[1, 0, 0], [0, 1, 0]]), "binding.facing_rot")),
        Case("binding_missing_field", "binding", s, _artifact(_set("binding", DELETE),
                                                              "binding")),
        Case("binding_bad_index", "binding", s, _artifact(
            _set("binding.key_joints.3.parent", 99), "binding.key_joints[3].parent")),
        Case("binding_bad_unit", "binding", s, _artifact(_set("source.unit", "furlong"),
                                                         "source.unit")),
        Case("binding_wrong_schema", "binding", s, _artifact(
            _set("schema.name", "hmimic.clip"), "hmimic.clip")),
        Case("binding_wrong_version", "binding", s, _artifact(_set("schema.version", 99),
                                                              "version 99")),
        Case("binding_other_robot", "binding", s, _other_robot),
    ]


def config_cases() -> list[Case]:
    every = ("bind", "retarget", "train")
    out = [
        Case("config_not_mapping", "config", every, _text("c.yaml", "- fps\n- 50\n")),
        Case("config_not_yaml", "config", every, _text("c.yaml", "plot: [true,\nup: y\n",
                                                       line=ANY_LINE)),
        Case("config_unknown_key", "config", every, _text("c.yaml", "no_such_field: 1\n",
                                                          field="no_such_field")),
        Case("config_binary_garbage", "config", every, _text("c.yaml", GARBAGE)),
    ]
    one = {"config_bind_wrong_type": ("bind", "plot: sometimes\n", "plot"),
           "config_bind_bad_value": ("bind", "up: x\n", "up"),
           "config_retarget_wrong_type": ("retarget", "fps: fast\n", "fps"),
           "config_retarget_out_of_range": ("retarget", "smoothing_alpha: 2\n",
                                            "smoothing_alpha"),
           "config_retarget_nested_unknown": ("retarget", "thresholds: {colour: 1}\n",
                                              "thresholds.colour"),
           "config_train_wrong_type": ("train", "seed: abc\n", "seed"),
           "config_train_out_of_range": ("train", "learning_rate: -1\n", "learning_rate"),
           "config_train_nested_range": ("train", "env: {num_envs: 0}\n", "env.num_envs")}
    out += [Case(k, "config", (stage,), _text("c.yaml", text, field=f))
            for k, (stage, text, f) in one.items()]
    return out


def manifest_cases() -> list[Case]:
    s = ("retarget",)
    return [
        Case("manifest_not_yaml", "manifest", s, _text("m.yaml", "labels: {walk: [\n",
                                                       line=ANY_LINE)),
        Case("manifest_missing_field", "manifest", s, _text("m.yaml", "labels: {}\n",
                                                            field="probabilities")),
        Case("manifest_negative", "manifest", s, _text(
            "m.yaml", "labels: {}\nprobabilities: {walk: -0.5}\n",
            field="probabilities.walk")),
    ]


def cases() -> list[Case]:
    return map_cases() + binding_cases() + config_cases() + manifest_cases()
