"""Issue 39's transition protocols (hmimic.eval.transitions): the schedules and the settling
time by hand, and both protocols on the committed walker, with their numbers traced back to
the recorded physics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hmimic.eval.transitions import UpDown, sequence_schedule, settle_time

ROOT = Path(__file__).resolve().parents[2]


def test_up_down_schedule_by_hand() -> None:
    plan = UpDown(v_max=1.0, accel=0.5, hold_start_s=2.0, hold_top_s=3.0)
    assert (plan.top_at_s, plan.down_at_s, plan.zero_at_s) == (4.0, 7.0, 9.0)
    f = plan.schedule(2)
    for s, v in ((0.0, 0.0), (3.0, 0.5), (5.0, 1.0), (8.0, 0.5), (9.5, 0.0)):
        np.testing.assert_allclose(f(0, s)[:, 0], v)
    g = sequence_schedule(((0.0, 5.0), (2.0, 5.0), (0.0, 5.0)), 1)
    assert [float(g(0, s)[0, 0]) for s in (4.99, 5.0, 9.9, 10.0, 20.0)] == [0, 2, 2, 0, 0]


def test_settle_time_by_hand() -> None:
    td = np.zeros(500, dtype=bool)  # 10 s at 50 Hz
    td[[10, 60, 80]] = True  # touchdowns at 0.2, 1.2, 1.6 s
    assert settle_time(td, 0.02, 2.0) == pytest.approx(1.62)  # still from the step after 1.6 s
    td[200] = True  # 4.0 s: the 1.62-4.0 gap (2.38 s) still counts
    assert settle_time(td, 0.02, 2.0) == pytest.approx(1.62)
    assert np.isnan(settle_time(td[:100], 0.02, 2.0))  # 2 s never pass in the window


def test_protocols_on_the_committed_walker(data_dir) -> None:
    """The walker up to 1 m/s and back at 0.5 m/s^2: it survives and its hold speed is the mean
    of its base's heading speed in the recording; the step sequence's survival counts falls."""
    from hmimic.eval.gait import heading_speed
    from hmimic.eval.transitions import step_transitions, sweep_up_down
    from hmimic.stages.evaluate import Context

    ctx = Context(ROOT / "models/jaxon-walk", None, 12345)
    res = sweep_up_down(ctx.env(2), ctx.act, 1.0, accel=0.5, hold_top_s=3.0,
                        joint_names=ctx.names)
    assert res["falls"] == 0 and set(res["table"]["phase"]) == {"up", "down"}
    rec, sch = res["recording"], res["schedule_s"]
    a, b = int(round(sch["top_at"] / rec.dt_s)), int(round(sch["down_at"] / rec.dt_s))
    speeds = [heading_speed(rec.base_pos_m[a:b, i], rec.base_quat_wxyz[a:b, i], rec.dt_s)[0]
              .mean() for i in range(2)]
    assert res["hold"]["speed_heading_m_s"] == pytest.approx(np.mean(speeds), rel=1e-9)
    assert res["hold"]["speed_heading_m_s"] > 0.5
    assert len(res["stood_again"]) == 2
    row = res["table"].iloc[-1]
    assert 0.5 < row["peak_force_bw"] < 4.0  # a walker's stance peaks at 1-2 body weights
    from hmimic.stages.protocols.transitions import hold_saturation

    sat = hold_saturation(ctx, res)
    assert list(sat["joint"]) == ctx.names
    assert ((sat["torque_on_envelope"] >= 0) & (sat["torque_on_envelope"] <= 1)).all()
    legs = sat[sat["joint"].str.contains("LEG")]
    assert (legs["speed_p95_ratio"] < 1.0).all()  # a walk is far from 17 rad/s
    steps = step_transitions(ctx.env(2), ctx.act, {"0-1-0": ((0.0, 2.0), (1.0, 4.0),
                                                              (0.0, 4.0))},
                             joint_names=ctx.names)
    t = steps["table"].iloc[0]
    assert t["survival"] == t["survived"] / t["episodes"]
    seg = steps["segments"]
    assert list(seg["command_m_s"]) == [0.0, 1.0, 0.0]


def test_sim2sim_sweep_in_the_standalone_runner(tmp_path, data_dir) -> None:
    """The walker exported and swept to 0.6 m/s at 0.3 m/s^2 in the standalone runner under
    the training physics: it survives, and its per-step heading speed is its base's."""
    from hmimic.deploy import runner as D
    from hmimic.stages._policy import write_policy_files
    from hmimic.stages.evaluate import Context

    ctx = Context(ROOT / "models/jaxon-walk", None, 12345)
    write_policy_files(ctx.tp, tmp_path / "policy")
    layout = D.load_layout(str(tmp_path / "policy.json"))
    pol = D.OnnxPolicy(str(tmp_path / "policy.onnx"))
    r = D.run_sweep(pol, ctx.xml, layout, D.Setup(), 0.6, accel=0.3, hold_top_s=2.0)
    assert r["survived"] and np.isnan(r["command_at_fall_m_s"])
    assert r["command_m_s"][-1] == pytest.approx(0.6) and r["command_m_s"][0] == 0.0
    assert 0.3 < float(np.mean(r["speed_heading_m_s"][-50:])) < 0.9


def _row(phase, lo, v, gait, f=1.0, stride=1.0, flight=0.0):
    return {"phase": phase, "bin_m_s": f"{lo:.2f}-{lo + 0.25:.2f}", "command_m_s": lo + 0.125,
            "speed_heading_m_s": v, "gait": gait, "step_freq_hz_l": f, "step_freq_hz_r": f,
            "stride_m": stride, "flight": flight, "envs_alive": 8}


def test_all_gait_targets_by_hand() -> None:
    """A made-up summary that tracks every bin within 0.3 m/s, runs from 2.5 m/s like the fit
    (1.28 Hz, 2.05 m at 2.5 m/s) and survives everything meets every target; one bin off by
    0.4 m/s, or a walk at 2.75, fails exactly its target."""
    from hmimic.eval.targets import all_gait_checks

    fit = {"step_freq_hz": {"intercept": 0.90, "slope": 0.152},
           "stride_m": {"intercept": 0.92, "slope": 0.452}}
    up = [_row("up", 0.0, 0.0, "stand")]
    for k in range(1, 14):
        lo = 0.25 * k
        v = lo + 0.125
        run = lo >= 2.5
        up.append(_row("up", lo, v, "run" if run else "walk", 0.90 + 0.152 * v if run else 1.0,
                       0.92 + 0.452 * v if run else 1.0, 0.3 if run else 0.0))
    s = {"table": up + [_row("down", 1.0, 1.1, "walk")], "falls": 0,
         "hold": {"speed_heading_m_s": 3.3}, "stood_within_3s": 8,
         "stood_again": [{}] * 8, "steps": [{"survival": 1.0}, {"survival": 0.97}],
         "run_fit": fit}
    ok = all_gait_checks(s)
    assert all(v for k, v in ok.items() if isinstance(v, bool)), ok
    up[5]["speed_heading_m_s"] += 0.4
    up[12]["gait"] = "walk"
    bad = all_gait_checks(s)
    failed = {k for k, v in bad.items() if v is False}
    assert failed == {"sweep_tracking", "run_from_2_5"}, failed
    assert bad["sweep_tracking_worst_m_s"] == pytest.approx(0.4)
    up[8]["speed_heading_m_s"] = None  # a bin every environment fell before (JSON's NaN)
    fell = all_gait_checks(s)
    assert not fell["sweep_tracking"] and fell["sweep_tracking_worst_m_s"] != 0.4


def test_the_card_renders_a_transitions_summary() -> None:
    from hmimic.stages.protocols import PROTOCOLS

    _transitions_lines = PROTOCOLS["transitions"].card

    t = {"v_max": 3.5, "falls": 1, "stood_again": [{}, {}], "stood_within_3s": 1,
         "hold": {"speed_heading_m_s": 3.31},
         "steps": [{"sequence": "0-2-0", "survived": 30, "episodes": 32}],
         "transitions": [{"from": "walk", "to": "run", "at_bin_m_s": "2.00-2.25"}],
         "targets": {"sweep_no_fall": False, "hold_speed": True, "sweep_tracking_worst_m_s": 0.2}}
    lines = _transitions_lines(t)
    assert "1 falls of 2" in lines[0] and "3.31 m/s" in lines[0] and "0-2-0 30/32" in lines[0]
    assert "walk -> run at 2.00-2.25" in lines[0]
    assert lines[1] == "- issue 39 targets met: hold_speed; missed: sweep_no_fall"
