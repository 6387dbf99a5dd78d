"""Malformed dataset and run inputs: dataset indexes (train --index, evaluate --index), the clip
Parquet files an index lists (train), checkpoints (train --resume, export, evaluate) and a
run's config.json (the same three)."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from tests.corpus.base import Base
from tests.corpus.case import GARBAGE, Built, Case, write

RUN_STAGES = ("train", "export", "evaluate")


def _index(edit: Callable[[dict[str, Any]], None], field: str | None) -> Callable:
    """The valid index (beside copies of its clips), edited."""
    def build(base: Base, folder: Path) -> Built:
        index = json.loads(base.index.read_text())
        for c in index["clips"]:
            (folder / c["clip"]).write_bytes((base.index.parent / c["clip"]).read_bytes())
        edit(index)
        return Built(write(folder, "index.json", json.dumps(index, indent=1)), field=field)
    return build


def _index_text(content: str | bytes, line: int | None = None) -> Callable:
    return lambda base, folder: Built(write(folder, "index.json", content), line=line)


def _probs(p: dict[str, float]) -> Callable[[dict[str, Any]], None]:
    return lambda index: index.update(label_probabilities=p)


def index_cases() -> list[Case]:
    s = ("train", "evaluate")
    return [
        Case("index_not_json", "index", s, _index_text('{"schema": ', line=1)),
        Case("index_binary_garbage", "index", s, _index_text(GARBAGE)),
        Case("index_not_mapping", "index", s, _index_text("[]\n")),
        Case("index_wrong_schema", "index", s, _index(
            lambda i: i.update(schema={"name": "hmimic.binding", "version": 2}), "schema")),
        Case("index_wrong_version", "index", s, _index(
            lambda i: i["schema"].update(version=99), "schema.version")),
        Case("index_missing_label", "index", s, _index(
            lambda i: i["clips"][0].pop("label"), "clips[0].label")),
        Case("index_clips_not_list", "index", s, _index(
            lambda i: i.update(clips="walk.parquet"), "clips")),
        Case("index_no_clips", "index", s, _index(lambda i: i.update(clips=[]), "clips")),
        Case("index_probabilities_sum", "index", s, _index(
            _probs({"walk": 0.5, "stand": 0.2}), "label_probabilities")),
        Case("index_probabilities_negative", "index", s, _index(
            _probs({"walk": 1.2, "stand": -0.2}), "label_probabilities.stand")),
        Case("index_probabilities_not_numbers", "index", s, _index(
            _probs({"walk": "most", "stand": 0.2}), "label_probabilities.walk")),
        Case("index_clip_missing_on_disk", "index", s, _index(
            lambda i: i["clips"][0].update(clip="gone.parquet"), "clips[0].clip")),
        Case("index_without_robot", "index", s, _index(lambda i: i.pop("robot"), "robot")),
        Case("index_robot_not_mapping", "index", s, _index(
            lambda i: i.update(robot="JAXON"), "robot")),
    ]


def _clip(edit: Callable[[pa.Table, dict[str, Any]], tuple[pa.Table, dict[str, Any]]],
          field: str | None) -> Callable:
    """An index listing one clip: the valid motion clip, its table or metadata edited."""
    def build(base: Base, folder: Path) -> Built:
        table = pq.read_table(base.clip)
        info = json.loads(table.schema.metadata[b"hmimic"])
        table, info = edit(table, info)
        clip = folder / "walk.parquet"
        pq.write_table(table.replace_schema_metadata({b"hmimic": json.dumps(info).encode()}),
                       clip)
        return Built(clip, arg=_one_clip_index(base, folder), field=field)
    return build


def _clip_bytes(make: Callable[[bytes], bytes]) -> Callable:
    def build(base: Base, folder: Path) -> Built:
        clip = write(folder, "walk.parquet", make(base.clip.read_bytes()))
        return Built(clip, arg=_one_clip_index(base, folder))
    return build


def _one_clip_index(base: Base, folder: Path) -> Path:
    index = json.loads(base.index.read_text())
    index["clips"] = index["clips"][:1]
    index["label_probabilities"] = {"walk": 1.0}
    return write(folder, "index.json", json.dumps(index, indent=1))


def _nan(table: pa.Table, info: dict[str, Any]) -> tuple[pa.Table, dict[str, Any]]:
    df = table.to_pandas()
    df.loc[7, "q_LLEG_JOINT3_rad"] = float("nan")
    return pa.Table.from_pandas(df, preserve_index=False), info


def _text_column(table: pa.Table, info: dict[str, Any]) -> tuple[pa.Table, dict[str, Any]]:
    df = table.to_pandas()
    df["root_pos_x_m"] = "here"
    return pa.Table.from_pandas(df, preserve_index=False), info


def _drop(*cols: str) -> Callable:
    return lambda t, info: (t.drop_columns(list(cols)), info)


def _meta(**changes: Any) -> Callable:
    def edit(t: pa.Table, info: dict[str, Any]) -> tuple[pa.Table, dict[str, Any]]:
        info = copy.deepcopy(info)
        for k, v in changes.items():
            info[k] = v
        return t, info
    return edit


def clip_cases() -> list[Case]:
    s = ("train",)
    return [
        Case("clip_missing_column", "index", s, _clip(_drop("root_pos_z_m"), "root_pos_z_m")),
        Case("clip_missing_joint", "index", s, _clip(
            _drop("q_RARM_JOINT3_rad", "dq_RARM_JOINT3_rad_s"), "q_")),
        Case("clip_nan_rows", "index", s, _clip(_nan, "q_LLEG_JOINT3_rad")),
        Case("clip_text_column", "index", s, _clip(_text_column, "root_pos_x_m")),
        Case("clip_wrong_schema_version", "index", s, _clip(
            _meta(schema={"name": "hmimic.clip", "version": 99}), "schema")),
        Case("clip_wrong_rate", "index", s, _clip(_meta(fps=30.0), "fps")),
        Case("clip_no_rate", "index", s, _clip(_meta(fps="fast"), "fps")),
        Case("clip_not_parquet", "index", s, _clip_bytes(lambda b: GARBAGE)),
        Case("clip_truncated", "index", s, _clip_bytes(lambda b: b[: len(b) // 2])),
    ]


def _run(make: Callable[[Base], bytes | dict[str, Any]], config: str | None = None,
         field: str | None = None, bad: str = "checkpoint.pt") -> Callable:
    """A run folder: checkpoint.pt (bytes, or a state torch.save writes) and config.json (the
    committed run's, or `config`); `bad` names the malformed one."""
    def build(base: Base, folder: Path) -> Built:
        import torch

        run = folder / "run"
        run.mkdir()
        content = make(base)
        if isinstance(content, bytes):
            (run / "checkpoint.pt").write_bytes(content)
        else:
            torch.save(content, run / "checkpoint.pt")
        write(run, "config.json", config if config is not None
              else (base.run / "config.json").read_text())
        return Built(run / bad, arg=run, field=field)
    return build


def _state(**changes: Any) -> Callable[[Base], dict[str, Any]]:
    return lambda base: base.state | changes


def _committed(base: Base) -> bytes:
    return (base.run / "checkpoint.pt").read_bytes()


def _without_actor(base: Base) -> dict[str, Any]:
    ac = {k: v for k, v in base.state["ac"].items() if not k.startswith("actor.0")}
    return base.state | {"ac": ac}


def checkpoint_cases() -> list[Case]:
    s = RUN_STAGES
    bad_cfg = lambda base: base.state | {"config": base.state["config"] | {"loss": "nope"}}  # noqa: E731
    return [
        Case("ckpt_truncated", "run", s, _run(lambda b: _committed(b)[: 1 << 20])),
        Case("ckpt_not_checkpoint", "run", s, _run(lambda b: b"not a checkpoint\n")),
        Case("ckpt_binary_garbage", "run", s, _run(lambda b: GARBAGE)),
        Case("ckpt_not_mapping", "run", s, _run(lambda b: {"weights": [1.0, 2.0]}, field="ac")),
        Case("ckpt_missing_weights", "run", s, _run(_without_actor, field="actor.0.weight")),
        Case("ckpt_bad_config", "run", s, _run(bad_cfg, field="config.critic.loss")),
        Case("ckpt_other_robot", "run", s, _run(
            lambda b: b.state | {"robot": b.g1_record}, field="unitree_g1")),
    ]


def run_config_cases() -> list[Case]:
    s = RUN_STAGES
    cfg = lambda **kw: json.dumps(kw)  # noqa: E731
    return [
        Case("runcfg_not_json", "run", s, _run(_committed, '{"config": {', bad="config.json")),
        Case("runcfg_no_config", "run", s, _run(_committed, cfg(meta={}), "config",
                                                "config.json")),
        Case("runcfg_bad_field", "run", s, _run(_committed, cfg(config={"loss": "nope"}),
                                                "loss", "config.json")),
        Case("runcfg_bad_robot", "run", s, _run(_committed, cfg(config={}, robot="JAXON"),
                                                "robot", "config.json")),
    ]


def cases() -> list[Case]:
    return index_cases() + clip_cases() + checkpoint_cases() + run_config_cases()
