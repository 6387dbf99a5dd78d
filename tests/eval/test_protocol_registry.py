"""Each evaluation protocol is one module of hmimic.stages.protocols holding its run, its
report section and its summary part; the registry and the config's names agree."""

from __future__ import annotations

import pandas as pd

from hmimic.eval.config import ALL_PROTOCOLS
from hmimic.stages.protocols import PROTOCOLS


def test_the_registry_is_the_configs_protocols_in_the_reports_order():
    assert tuple(PROTOCOLS) == ALL_PROTOCOLS
    for name, p in PROTOCOLS.items():
        assert p.name == name and callable(p.run) and callable(p.section)
        assert p.run.__module__ == f"hmimic.stages.protocols.{name}"  # one module each


def test_a_section_and_a_summary_from_a_result():
    table = pd.DataFrame([{"step_height_mm": 50.0, "success": 0.5, "falls": 1}])
    r = {"table": table, "files": ["stairs.parquet"]}
    section = PROTOCOLS["stairs"].section(r)
    assert section[0] == "## Blind stairs (`stairs`)" and any("50" in s for s in section)
    assert PROTOCOLS["stairs"].summary(r) == {"stairs": [{"step_height_mm": 50.0,
                                                           "success": 0.5, "falls": 1}]}
