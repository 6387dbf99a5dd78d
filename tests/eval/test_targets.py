"""The walking targets and the ablation table of `hmimic evaluate --compare`."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from hmimic.eval.targets import walk_target_checks
from hmimic.stages._compare import compare_runs, config_changes

REF = {"step_freq_hz_ref": 0.9, "stride_m_ref": 1.2, "duty_ref": 0.5,
       "joints_near_limit_over_20pct_ref": 1.0}
GOOD = {"step_freq_hz_policy": 1.1, "stride_m_policy": 0.9, "clearance_m_policy": 0.06,
        "slip_m_s_policy": 0.04, "duty_policy": 0.62, "yaw_rate_deg_s_policy": -0.4,
        "joints_near_limit_over_20pct_policy": 1.0}


def test_a_row_within_every_tolerance_passes_and_each_miss_is_named():
    assert all(walk_target_checks(REF | GOOD).values())
    misses = {"step_freq": {"step_freq_hz_policy": 1.2},      # 1.2 / 0.9 = +33 %
              "stride": {"stride_m_policy": 0.8},             # -33 %
              "clearance": {"clearance_m_policy": 0.049},
              "slip": {"slip_m_s_policy": 0.051},
              "duty": {"duty_policy": 0.34},
              "heading": {"yaw_rate_deg_s_policy": 0.6},
              "joint_limits": {"joints_near_limit_over_20pct_policy": 2.0}}
    for name, change in misses.items():
        checks = walk_target_checks(REF | GOOD | change)
        assert [k for k, ok in checks.items() if not ok] == [name]


def test_unmeasured_metrics_fail():
    row = REF | GOOD | {"stride_m_policy": float("nan"), "clearance_m_policy": None}
    checks = walk_target_checks(row)
    assert not checks["stride"] and not checks["clearance"] and checks["slip"]


def test_config_changes_name_the_fields_an_arm_changed():
    base = {"loss": "wgan-sb", "eta": 0.3, "torch_threads": 1, "env": {"rewards": {"style": 0.5}}}
    arm = {"loss": "wgan-sb", "eta": 0.5, "torch_threads": 2, "env": {"rewards": {"style": 0.0}},
           "only_new": 1}
    assert config_changes([base, arm]) == ["-", "env.rewards.style=0.0, eta=0.5"]


def _fake_run(root, name, cfg, d_gen, summary=None):
    run = root / name
    (run / "evaluation").mkdir(parents=True)
    it = np.arange(1, 101)
    pd.DataFrame({"iteration": it, "samples": it * 10, "critic/d_ref_mean": np.full(100, 2.0),
                  "critic/d_gen_mean": np.where(it > 90, d_gen, -9.0),
                  "reward/style_reward": np.exp(np.where(it > 90, d_gen, -9.0))}
                 ).to_parquet(run / "metrics.parquet")
    (run / "config.json").write_text(json.dumps({"config": cfg}))
    if summary:
        (run / "evaluation" / "summary.json").write_text(json.dumps(summary))
    return run


def test_compare_reports_last_tenth_means_w1_excess_and_gait_targets(tmp_path):
    gait_row = {"clip": "walk_a", "label": "walk", "command_m_s": 1.0, "survived": "2/2"}
    summary = {"gait": {"table": [gait_row | REF | GOOD,
                                  {"clip": "stand", "label": "stand"}],
                        "w1": [{"reference": "label:walk", "group": "all", "w1_mean": 9.0,
                                "floor_mean": 7.5}]}}
    a = _fake_run(tmp_path, "a", {"loss": "wgan-sb", "eta": 0.3}, -4.0)
    b = _fake_run(tmp_path, "b", {"loss": "bce", "eta": 0.3}, -1.0, summary)
    res = compare_runs([a, b], tmp_path / "cmp")
    ta, tb = res["table"]
    assert ta["D_gen"] == -4.0 and tb["D_gen"] == -1.0 and ta["samples"] == 1000
    assert np.isclose(tb["rS_mean"], np.exp(-1.0)) and ta["changes"] == "-"
    assert tb["changes"] == "critic.loss=bce" and np.isclose(tb["w1_walk_excess"], 1.5)
    assert "w1_walk" not in ta or ta["w1_walk"] is None
    # a field newer than the first run's config is compared with its default, not dropped
    c = _fake_run(tmp_path, "c", {"loss": "wgan-sb", "eta": 0.3, "critic_condition": "label",
                                  "env": {"commands": {"mode": "reference"}}}, -4.0)
    assert compare_runs([a, c], tmp_path / "cmp2")["table"][1]["changes"] == \
        "critic.condition=label, env.commands.mode=reference"
    assert [(g["run"], g["clip"], g["targets"]) for g in res["gait"]] == [("b", "walk_a", "7/7")]
    text = (tmp_path / "cmp" / "compare.md").read_text()
    assert "Gait at matched commands" in text and "1.1 / 0.9" in text
