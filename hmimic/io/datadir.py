"""The data directory: where mocap clips and robot models are read from.

Resolution order: an explicit `--data-dir`, the `HMIMIC_DATA` environment variable,
`../shared/data` (relative to the working directory, then to the repository) when it exists,
else `data/raw`. Nothing under it is ever copied into the repository.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from hmimic.errors import DataNotFoundError

_REPO = Path(__file__).resolve().parents[2]


def default_candidates() -> list[Path]:
    return [Path.cwd() / "../shared/data", _REPO / "../shared/data", Path.cwd() / "data/raw"]


def resolve_data_dir(explicit: str | Path | None = None, must_exist: bool = True) -> Path:
    if explicit is not None:
        p = Path(explicit)
    elif os.environ.get("HMIMIC_DATA"):
        p = Path(os.environ["HMIMIC_DATA"])
    else:
        p = next((c for c in default_candidates() if c.is_dir()), Path("data/raw"))
    if must_exist and not p.is_dir():
        raise DataNotFoundError(f"data directory {p} not found; set HMIMIC_DATA, pass --data-dir, "
                                "or run 'hmimic data fetch'")
    return p.resolve() if p.exists() else p


@dataclass(frozen=True)
class DataEntry:
    kind: str  # "clip" or "robot"
    path: Path
    licence: str | None


def _licences(sources_md: Path) -> dict[str, str]:
    """File name -> licence cell from a SOURCES.md table with a 'licence' column."""
    if not sources_md.is_file():
        return {}
    out: dict[str, str] = {}
    col: int | None = None
    for line in sources_md.read_text().splitlines():
        if not line.startswith("|"):
            col = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        lowered = [c.lower() for c in cells]
        if col is None and ("licence" in lowered or "license" in lowered):
            col = lowered.index("licence" if "licence" in lowered else "license")
            continue
        if col is not None and len(cells) > col and not re.fullmatch(r"[-: ]+", cells[0]):
            out[cells[0]] = cells[col]
    return out


def list_data(root: Path) -> list[DataEntry]:
    """Every BVH clip and URDF robot under the data directory, with licences where known."""
    entries: list[DataEntry] = []
    for kind, pattern in (("clip", "*.bvh"), ("robot", "*.urdf")):
        for path in sorted(root.rglob(pattern)):
            lic = _licences(path.parent / "SOURCES.md")
            entries.append(DataEntry(kind, path, lic.get(path.name) or _first_match(lic)))
    return entries


def _first_match(lic: dict[str, str]) -> str | None:
    """For a folder whose SOURCES.md lists one licence for several files (robot models)."""
    values = set(lic.values()) - {""}
    return values.pop() if len(values) == 1 else None


def find_clips(root: Path) -> list[Path]:
    mocap = root / "mocap"
    return sorted((mocap if mocap.is_dir() else root).glob("*.bvh"))


def default_robot_urdf(root: Path, relative: str) -> Path:
    p = root / relative
    if not p.is_file():
        raise DataNotFoundError(f"robot model {p} not found in the data directory {root}")
    return p
