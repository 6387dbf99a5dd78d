"""Stage helpers for `hmimic data`: listing and fetching the data directory."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from hmimic.io.datadir import DataEntry, list_data, resolve_data_dir
from hmimic.io.fetch import FetchOutcome, fetch_all


def list_entries(data_dir: Path | None) -> tuple[Path, list[DataEntry]]:
    root = resolve_data_dir(data_dir)
    return root, list_data(root)


def fetch(dest: Path, mirror: str | None,
          progress: Callable[[FetchOutcome], None] | None = None) -> list[FetchOutcome]:
    return fetch_all(dest, mirror, progress)
