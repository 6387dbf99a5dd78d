"""The data directory (HMIMIC_DATA, default ../shared/data): these tests need the robots."""

from __future__ import annotations

from pathlib import Path

import pytest

from hmimic.io.datadir import resolve_data_dir


@pytest.fixture(scope="session")
def data_dir() -> Path:
    root = resolve_data_dir()
    if not (root / "robots").is_dir():
        pytest.fail(f"{root}: no robots/ (set HMIMIC_DATA)")
    return root
