"""Retargeted clip artifact: one Parquet file per clip (schema hmimic.clip v2; v2 added the
robot's spec record, `robot`; v1 files still read, as JAXON clips).

Columns (plain pandas can read them): time_s; root_pos_{x,y,z}_m (world); root_quat_{w,x,y,z}
(world, scalar first); root_lin_vel_world_{x,y,z}_m_s; root_ang_vel_world_{x,y,z}_rad_s;
q_<JOINT>_rad and dq_<JOINT>_rad_s per actuated joint (robot joint names); key_<frame>_{x,y,z}_m
and ee_<frame>_{x,y,z}_m (world); contact_left, contact_right. The file's key-value metadata
`hmimic` holds schema, meta (versions, hashes, resolved config) and the quality report.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from hmimic.errors import InputFileError
from hmimic.io.artifacts import atomic_path

SCHEMA = {"name": "hmimic.clip", "version": 2}
READABLE_VERSIONS = (1, 2)


def clip_frame(t_s, root_pos, root_quat_wxyz, lin_vel, ang_vel, joints, q, dq, frames,
               frame_pos, contact) -> pd.DataFrame:
    cols: dict[str, Any] = {"time_s": t_s}
    for i, a in enumerate("xyz"):
        cols[f"root_pos_{a}_m"] = root_pos[:, i]
    for i, a in enumerate("wxyz"):
        cols[f"root_quat_{a}"] = root_quat_wxyz[:, i]
    for i, a in enumerate("xyz"):
        cols[f"root_lin_vel_world_{a}_m_s"] = lin_vel[:, i]
    for i, a in enumerate("xyz"):
        cols[f"root_ang_vel_world_{a}_rad_s"] = ang_vel[:, i]
    for j, name in enumerate(joints):
        cols[f"q_{name}_rad"] = q[:, j]
    for j, name in enumerate(joints):
        cols[f"dq_{name}_rad_s"] = dq[:, j]
    for k, (kind, name) in enumerate(frames):
        for i, a in enumerate("xyz"):
            cols[f"{kind}_{name}_{a}_m"] = frame_pos[:, k, i]
    cols["contact_left"], cols["contact_right"] = contact[:, 0], contact[:, 1]
    return pd.DataFrame(cols)


#: Fields that change from run to run with the same inputs: kept out of the file, so the same
#: inputs and seed give a byte-identical clip (the stage's summary and index record them).
RUN_VARYING = {"meta": ("created",), "quality": ("solve_frames_per_s",)}


def write_clip(path: str | Path, df: pd.DataFrame, meta: dict[str, Any]) -> None:
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = {k: ({f: x for f, x in v.items() if f not in RUN_VARYING[k]}
                if k in RUN_VARYING and isinstance(v, dict) else v) for k, v in meta.items()}
    info = {"schema": SCHEMA, **meta}
    table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                           b"hmimic": json.dumps(info).encode()})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)


def read_clip_meta(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, "file not found")
    try:
        md = pq.read_schema(p).metadata or {}
    except (pa.ArrowInvalid, OSError) as e:
        raise InputFileError(p, f"not a Parquet file ({e})") from None
    if b"hmimic" not in md:
        raise InputFileError(p, "no hmimic metadata: not a retargeted clip")
    info = json.loads(md[b"hmimic"])
    got = info.get("schema") or {}
    if got.get("name") != SCHEMA["name"] or got.get("version") not in READABLE_VERSIONS:
        raise InputFileError(p, f"unsupported clip schema {info.get('schema')}; expected {SCHEMA}")
    return info


def read_clip(path: str | Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    info = read_clip_meta(path)
    return pd.read_parquet(path), info


def joint_columns(df: pd.DataFrame) -> list[str]:
    return [c[2:-4] for c in df.columns if c.startswith("q_") and c.endswith("_rad")]


def as_array(df: pd.DataFrame, prefix: str, suffix: str, names: list[str]) -> np.ndarray:
    return df[[f"{prefix}{n}{suffix}" for n in names]].to_numpy()
