"""Files shipped inside the package (hmimic/data): families, robot specs, the clip manifest,
data sources. Read here so the core packages receive parsed mappings."""

from __future__ import annotations

from importlib import resources
from typing import Any

import yaml


def package_text(relative: str) -> str:
    return resources.files("hmimic.data").joinpath(relative).read_text()


def package_yaml(relative: str) -> Any:
    return yaml.safe_load(package_text(relative))


def package_names(folder: str, suffix: str) -> list[str]:
    """Names (without suffix) of the package files in `folder` that end with `suffix`."""
    root = resources.files("hmimic.data").joinpath(folder)
    return sorted(p.name[:-len(suffix)] for p in root.iterdir() if p.name.endswith(suffix))
