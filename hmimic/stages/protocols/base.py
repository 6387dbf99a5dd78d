"""One evaluation protocol: its run (the physics into tables, figures and videos written in the
report folder), its report.md section, its part of summary.json and its model-card lines."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

Result = dict[str, Any]


@dataclass(frozen=True)
class Protocol:
    name: str
    #: (context, report folder, EvaluateConfig, dataset index or None) -> the protocol's result
    run: Callable[[Any, Path, Any, Path | None], Result]
    section: Callable[[Result], list[str]]  # report.md lines
    summary: Callable[[Result], Result]  # summary.json keys (usually just the protocol's name)
    #: its summary.json part -> the model card's lines (hmimic card); none by default
    card: Callable[[Result], list[str]] = lambda part: []
