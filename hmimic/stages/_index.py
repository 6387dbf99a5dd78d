"""Shared by the stages (not a stage): the dataset index (retarget's `index.json`, schema
hmimic.dataset_index v1/v2) and the retargeted clips it lists, read and checked before anything
is built from them. Every error names the file and the field (JSON key, Parquet column)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.errors import InputFileError
from hmimic.io.artifacts import read_json_file
from hmimic.io.clip_artifact import joint_columns, read_clip_meta
from hmimic.sim.reference import ClipArrays, clip_arrays_from_frame

INDEX_SCHEMA = "hmimic.dataset_index"
INDEX_VERSIONS = (1, 2)
#: the label probabilities of an index sum to 1 within this (retarget writes them normalised)
PROBABILITY_TOL = 1e-6
ROOT_COLUMNS = (["time_s"] + [f"root_pos_{a}_m" for a in "xyz"]
                + [f"root_quat_{a}" for a in "wxyz"]
                + [f"root_lin_vel_world_{a}_m_s" for a in "xyz"]
                + [f"root_ang_vel_world_{a}_rad_s" for a in "xyz"])


def _schema(path: Path, index: Any) -> None:
    if not isinstance(index, dict):
        raise InputFileError(path, f"expected a {INDEX_SCHEMA} object, got "
                             f"{type(index).__name__}")
    got = index.get("schema")
    if not isinstance(got, dict) or got.get("name") != INDEX_SCHEMA:
        raise InputFileError(path, f"field 'schema': expected name {INDEX_SCHEMA!r}, got {got!r}")
    if got.get("version") not in INDEX_VERSIONS:
        raise InputFileError(path, f"field 'schema.version': {got.get('version')!r} is not "
                             f"read by this hmimic (reads {INDEX_VERSIONS}); re-run retarget")


def _clips(path: Path, clips: Any) -> None:
    if not isinstance(clips, list) or not clips:
        raise InputFileError(path, "field 'clips': expected a non-empty list of clips")
    for i, c in enumerate(clips):
        if not isinstance(c, dict):
            raise InputFileError(path, f"field 'clips[{i}]': expected an object")
        for key in ("clip", "label"):
            if not isinstance(c.get(key), str) or not c[key]:
                raise InputFileError(path, f"field 'clips[{i}].{key}': missing or not a "
                                     "string")
        if not (path.parent / c["clip"]).is_file():
            raise InputFileError(path, f"field 'clips[{i}].clip': {c['clip']} not found "
                                 "beside the index")


def _probabilities(path: Path, probs: Any) -> None:
    if not isinstance(probs, dict) or not probs:
        raise InputFileError(path, "field 'label_probabilities': expected a mapping label -> p")
    for k, v in probs.items():
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                or v < 0:
            raise InputFileError(path, f"field 'label_probabilities.{k}': {v!r} is not a "
                                 "probability (a number >= 0)")
    total = float(sum(probs.values()))
    if abs(total - 1.0) > PROBABILITY_TOL:
        raise InputFileError(path, f"field 'label_probabilities': the probabilities sum to "
                             f"{total:.6g}, not 1")


def read_index(index_path: Path) -> dict[str, Any]:
    """A dataset index, checked: schema, clip entries (file and label), label probabilities
    (numbers >= 0 that sum to 1), the robot record (an object: the robot it was retargeted to)."""
    if not index_path.is_file():
        raise InputFileError(index_path, "dataset index not found; run 'hmimic retarget'")
    index = read_json_file(index_path, "dataset index")
    _schema(index_path, index)
    _clips(index_path, index.get("clips"))
    _probabilities(index_path, index.get("label_probabilities"))
    if "robot" not in index or index["robot"] is None:
        raise InputFileError(index_path, "field 'robot': missing (an index from before the robot "
                             "spec); run 'hmimic retarget' again")
    if not isinstance(index["robot"], dict):
        raise InputFileError(index_path, "field 'robot': expected an object")
    return index


def _read_frame(path: Path) -> pd.DataFrame:
    try:
        return pd.read_parquet(path)
    except Exception as e:  # noqa: BLE001 (a corrupt Parquet file: pyarrow's many errors)
        raise InputFileError(path, f"cannot read the Parquet data ({type(e).__name__})") \
            from None


def _check_columns(path: Path, df: pd.DataFrame, soles: tuple[str, str],
                   joints: tuple[str, ...] | None) -> None:
    names = joint_columns(df)
    if joints is not None and tuple(names) != tuple(joints):
        raise InputFileError(path, f"the clip's q_ columns ({len(names)} joints) are not the "
                             f"robot's {len(joints)} actuated joints in order")
    need = ROOT_COLUMNS + [f"dq_{n}_rad_s" for n in names]
    need += [f"ee_{s}_{a}_m" for s in soles for a in "xyz"]
    cols = [f"q_{n}_rad" for n in names] + need
    missing = [c for c in need if c not in df.columns]
    if not names or missing:
        raise InputFileError(path, f"missing column {(missing or ['q_<joint>_rad'])[0]!r}")
    if len(df) < 2:
        raise InputFileError(path, f"the clip has {len(df)} rows; a motion needs 2 or more")
    text = next((c for c in cols if not pd.api.types.is_numeric_dtype(df[c])), None)
    if text is not None:
        raise InputFileError(path, f"column {text!r}: not numbers ({df[text].dtype})")
    values = df[cols].to_numpy(dtype=np.float64, na_value=np.nan)
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputFileError(path, f"column {cols[col]!r}: NaN or inf in row {row}")


def read_reference_clip(path: Path, label: str = "unlabelled",
                        soles: tuple[str, str] = ("L_SOLE", "R_SOLE"),
                        joints: tuple[str, ...] | None = None,
                        rate_hz: float | None = None) -> ClipArrays:
    """A retargeted clip as arrays, checked: schema, `fps` (the policy rate, where given),
    columns (the robot's joints, where known), finite values."""
    info = read_clip_meta(path)
    fps = info.get("fps")
    if isinstance(fps, bool) or not isinstance(fps, int | float) or not fps > 0:
        raise InputFileError(path, f"field 'fps': {fps!r} is not a rate in Hz")
    if rate_hz is not None and abs(fps - rate_hz) > 1e-6 * rate_hz:
        raise InputFileError(path, f"field 'fps': the clip is at {fps:g} Hz but the policy runs "
                             f"at {rate_hz:g} Hz (timestep x substeps); retarget with "
                             f"--fps {rate_hz:g}")
    df = _read_frame(path)
    _check_columns(path, df, soles, joints)
    return clip_arrays_from_frame(df, float(fps), path.stem, label, str(path), soles)
