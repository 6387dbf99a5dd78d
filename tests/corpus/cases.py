"""The malformed-input corpus: every case, with the stages that read its file. The files are
built at test time (tests/corpus/base.py makes the valid inputs they are derived from)."""

from __future__ import annotations

from tests.corpus import bvh_cases, robot_cases, run_cases, text_cases
from tests.corpus.case import ANY_LINE, Built, Case

CASES: list[Case] = (bvh_cases.cases() + robot_cases.cases() + text_cases.cases()
                     + run_cases.cases())
BY_ID: dict[str, Case] = {c.id: c for c in CASES}
assert len(BY_ID) == len(CASES), "case ids must be unique"

__all__ = ["ANY_LINE", "BY_ID", "CASES", "Built", "Case"]
