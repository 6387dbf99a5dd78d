"""Per-joint posture gaps between policy and reference (hmimic.eval.posture.joint_gaps): the
z-score by hand on synthetic joints, and in the gait protocol on a committed walker, where the
per-joint amplitudes must agree with the per-group ones the gait table reports."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hmimic.eval.posture import joint_gaps

ROOT = Path(__file__).resolve().parents[2]


def test_z_is_the_mean_gap_in_reference_spreads_largest_first():
    t = np.linspace(0, 8 * np.pi, 2000, endpoint=False)
    ref = np.stack([0.4 * np.sin(t), np.full_like(t, 0.3), 0.2 * np.cos(t)], axis=1)
    pol = ref.copy()
    pol[:, 0] += 0.1  # 0.1 rad off a joint of std 0.4 / sqrt(2)
    pol[:, 1] -= 0.2  # a joint the reference holds still: the 0.05 rad floor applies
    pol[:, 2] *= 0.5  # same mean, half the swing
    rows = joint_gaps(pol, ref, ["a", "b", "c"])
    assert [r["joint"] for r in rows] == ["b", "a", "c"]
    by = {r["joint"]: r for r in rows}
    assert by["b"]["z"] == pytest.approx(-0.2 / 0.05)
    assert by["a"]["z"] == pytest.approx(0.1 / (0.4 / np.sqrt(2)), rel=1e-3)
    assert by["c"]["z"] == pytest.approx(0.0, abs=1e-9)
    assert by["c"]["amplitude_rad_policy"] == pytest.approx(0.5 * by["c"]["amplitude_rad_ref"])
    assert len(joint_gaps(pol, ref, ["a", "b", "c"], top=2)) == 2


def test_gait_protocol_reports_joint_gaps_and_contact_slip_consistent_with_its_table(
        retargeted):
    from hmimic.eval import protocols as P
    from hmimic.stages._sim import load_reference
    from hmimic.stages.evaluate import Context

    run = ROOT / "models/jaxon-walk"
    ctx = Context(run, None, 12345)
    clips = [c for c in load_reference(retargeted).clips if c.name == "cmu_02_01_walk"]
    res = P.gait_vs_reference(ctx.env, ctx.act, clips, 1, ctx.names, window_s=3.0)
    gaps, row = res["joint_gaps"], res["table"].iloc[0]
    assert len(gaps) == len(ctx.names) and set(gaps["joint"]) == set(ctx.names)
    assert np.all(np.diff(np.abs(gaps["z"].to_numpy())) <= 1e-12)
    larm = gaps[gaps["joint"].str.startswith("LARM")]
    assert larm["amplitude_rad_policy"].mean() == pytest.approx(row["amplitude_rad_LARM_policy"])
    assert larm["amplitude_rad_ref"].mean() == pytest.approx(row["amplitude_rad_LARM_ref"])
    # the contact-point slip: recorded per step, reduced over the window as the table says
    from hmimic.eval.gait import contact_slip_metrics, force_contact
    start, stop = res["window"]
    w = res["recording"].env(0, start, stop)
    stance = force_contact(w["sole_force_z_n"], res["recording"].dt_s)  # the robot's rule
    want = contact_slip_metrics(w["contact_slip_m_s"], stance)
    assert row["contact_slip_m_s_policy"] == pytest.approx(want["contact_slip_m_s"])
    assert 0.0 < row["contact_slip_m_s_policy"] < 0.3 and np.isnan(row["contact_slip_m_s_ref"])
