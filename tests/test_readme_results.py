"""The README's results table is the generator's output from the kept models' summaries
(hmimic.stages.results): a figure typed by hand, or a summary changed without `make readme`,
fails here."""

from __future__ import annotations

import json
from pathlib import Path

from hmimic.stages.results import readme_block, result_row, results_block

ROOT = Path(__file__).resolve().parents[1]


def test_readme_table_is_generated_from_the_summaries() -> None:
    assert readme_block(ROOT / "README.md") == results_block(ROOT / "models"), \
        "README results table out of date: run make readme"


def test_a_row_from_a_made_up_summary(tmp_path) -> None:
    run = tmp_path / "m"
    (run / "evaluation").mkdir(parents=True)
    (run / "config.json").write_text(json.dumps({"robot": {"spec": {"name": "R"}}}))
    gait_row = {"clip": "cmu_02_01_walk", "step_freq_hz_policy": 1.0, "step_freq_hz_ref": 1.0,
                "stride_m_policy": 1.0, "stride_m_ref": 1.0, "clearance_m_policy": 0.1,
                "slip_m_s_policy": 0.01, "duty_policy": 0.5, "duty_ref": 0.5,
                "yaw_rate_deg_s_policy": 0.1, "joints_near_limit_over_20pct_policy": 0,
                "joints_near_limit_over_20pct_ref": 0}
    bins = [{"bin_m_s": f"{lo:.2f}-{lo + 0.25:.2f}", "tracking_error_m_s": e, "falls": f}
            for lo, e, f in ((0.0, 0.0, 0), (0.25, 0.5, 0), (0.5, 0.1, 0), (0.75, 0.2, 0),
                             (1.0, 0.1, 1), (1.25, 0.1, 0))]
    (run / "evaluation/summary.json").write_text(json.dumps({
        "meta": {"git_commit": "abcdef123", "config": {"seed": 7}},
        "sweep": {"table": bins}, "gait": {"table": [gait_row]},
        "stand": {"survival": 0.9375, "episodes": 128, "survival_ci95": [0.88, 0.97]},
        "sim2sim": {"table": [{"survival": 1.0}, {"survival": 0.5}, {"survival": 1.0}]}}))
    assert result_row(run) == ["`m`", "R", "0.50-1.00 m/s", "7/7 / -", "94% of 128 (88%-97%)",
                               "2/3", "abcdef1, seed 7"]
