"""Gait detection on synthetic trajectories with known answers."""

import numpy as np
import pytest

from hmimic.eval.gait import (
    ContactRule,
    contact_slip_metrics,
    fill_short_swings,
    gait_metrics,
    heading_speed,
    kinematic_contact,
    per_cycle_speed,
    stance_phase_slip,
)
from hmimic.eval.posture import near_limit_fraction, posture_metrics


def synthetic_gait(freq_hz, duty, stride_m, lift_m, seconds=6.0, dt=0.005, flight=False):
    """Both feet stepping at freq_hz in antiphase, straight along +x; the base moves at the
    mean foot speed. Returns sole positions (T, 2, 3), base pos (T, 3), quat (T, 4), dt."""
    t = np.arange(0.0, seconds, dt)
    feet = np.zeros((len(t), 2, 3))
    period = 1.0 / freq_hz
    for f in range(2):
        phase = ((t / period) + 0.5 * f) % 1.0
        cycles = np.floor(t / period + 0.5 * f)
        swing = phase >= duty
        s = np.where(swing, (phase - duty) / (1 - duty), 0.0)  # 0..1 within the swing
        x = stride_m * (cycles + np.where(swing, s, 0.0))
        feet[:, f, 0] = x
        feet[:, f, 1] = 0.1 if f == 0 else -0.1
        feet[:, f, 2] = np.where(swing, lift_m * np.sin(np.pi * s), 0.0)
    base = np.zeros((len(t), 3))
    base[:, 0] = stride_m * freq_hz * t
    base[:, 2] = 0.9
    quat = np.tile([1.0, 0, 0, 0], (len(t), 1))
    return feet, base, quat, dt


def test_walk_at_0_9_hz():
    feet, base, quat, dt = synthetic_gait(0.9, 0.62, 1.2, 0.15)
    m = gait_metrics(feet, base, quat, dt)
    assert m["step_freq_hz"] == pytest.approx(0.9, rel=0.02)
    assert m["stride_m"] == pytest.approx(1.2, rel=0.02)
    # finite differences and the thresholds move the swing edges by about a frame
    assert 0.60 <= m["duty"] <= 0.70
    assert m["clearance_m"] == pytest.approx(0.15, rel=0.02)
    assert m["double_support"] > 0.2 and m["flight"] == 0.0
    assert m["slip_m_s"] < 0.3
    assert m["speed_heading_m_s"] == pytest.approx(1.08, rel=0.01)
    assert m["gait"] == "walk"


def test_stance_phase_slip_locates_a_skid_at_touchdown():
    """Two stances of 6 frames: the first two frames of each skid at 0.2 m/s, the rest stand;
    a stance touching the window's edge and one too short to split do not count."""
    c = np.array([1, 1, 0, 1, 1, 1, 1, 1, 1, 0, 0, 1, 1, 1, 1, 1, 1, 0, 1, 0, 1], bool)
    v = np.zeros(len(c))
    v[[0, 1]] = 9.0  # the edge stance: ignored
    v[[3, 4, 11, 12]] = 0.2
    v[18] = 9.0  # a one-frame stance: ignored
    np.testing.assert_allclose(stance_phase_slip(c, v), [0.2, 0.0, 0.0])
    assert np.isnan(stance_phase_slip(np.ones(5, bool), v[:5])).all()  # no interior stance


def test_a_skid_at_touchdown_shows_in_the_early_stance_slip():
    feet, base, quat, dt = synthetic_gait(0.9, 0.62, 1.2, 0.15)
    slid = feet.copy()
    for f in range(2):  # each foot slides 2 cm forward over its first 0.1 s of stance (0.2 m/s)
        on = (slid[:, f, 2] == 0.0)
        starts = np.flatnonzero(on[1:] & ~on[:-1]) + 1
        for s0 in starts:
            n = int(0.1 / dt)
            slid[s0:s0 + n, f, 0] -= np.linspace(0.02, 0.0, n)
    m0, m1 = gait_metrics(feet, base, quat, dt), gait_metrics(slid, base, quat, dt)
    assert m0["slip_early_m_s"] < 0.02 and m0["slip_late_m_s"] < 0.02
    # the first third of a 0.69 s stance holds the 0.1 s skid: about 0.2 * 0.1 / 0.23
    assert m1["slip_early_m_s"] == pytest.approx(0.087, abs=0.02)
    assert m1["slip_mid_m_s"] < 0.02
    assert m1["slip_late_m_s"] == pytest.approx(m0["slip_late_m_s"], abs=0.01)


def test_contact_slip_is_averaged_over_the_stance_frames_of_the_kinematic_rule():
    feet, base, quat, dt = synthetic_gait(0.9, 0.62, 1.2, 0.15)
    on = feet[..., 2] == 0.0  # the synthetic feet touch exactly while flat on the floor
    speed = np.where(on, 0.01, np.nan)  # 1 cm/s at every contact, none in the air
    speed[:, 1] = np.where(on[:, 1], 0.03, np.nan)
    m = contact_slip_metrics(speed, kinematic_contact(feet, dt))
    # the rule's stance edges (about a frame) hold no contact: they are left out, not zeros
    assert m["contact_slip_m_s"] == pytest.approx(0.02, abs=1e-9)
    assert m["contact_slip_late_m_s"] == pytest.approx(0.02, abs=1e-9)


def test_shuffle_at_9_hz_with_low_lift():
    """The committed policy's failure: tiny sliding steps; the speed rule still sees swings."""
    feet, base, quat, dt = synthetic_gait(9.0, 0.4, 0.1, 0.02)
    m = gait_metrics(feet, base, quat, dt)
    assert m["step_freq_hz"] == pytest.approx(9.0, rel=0.02)
    assert m["stride_m"] == pytest.approx(0.1, rel=0.05)
    assert m["clearance_m"] < 0.03
    # duty 0.4 in antiphase (plus the speed threshold at the swing edges): both feet "off"
    # 30% of the time by the kinematic rule, which reads it as a run ...
    assert m["flight"] == pytest.approx(0.3, abs=0.03) and m["gait"] == "run"
    from hmimic.eval.gait import classify_gait

    m["flight_force"] = 0.0  # ... but the force sensors say the sliding feet never left
    assert classify_gait(m) == "walk"


def test_chatter_is_not_a_step():
    c = np.ones(100, dtype=bool)
    c[20:22] = False  # 10 ms at 200 Hz
    c[50:70] = False  # 100 ms: a real swing
    out = fill_short_swings(c, 0.005, 0.06)
    assert out[20:22].all() and not out[50:70].any()


def test_standing_is_stand():
    feet, base, quat, dt = synthetic_gait(1.0, 0.6, 0.0, 0.0)
    m = gait_metrics(feet, base, quat, dt)
    assert m["gait"] == "stand" and m["steps_l"] == 0 and m["duty"] == 1.0


def test_flight_phase_makes_a_run():
    feet, base, quat, dt = synthetic_gait(1.4, 0.35, 2.0, 0.2)
    m = gait_metrics(feet, base, quat, dt)
    assert m["gait"] == "run"
    assert m["flight"] == pytest.approx(0.3, abs=0.05)


def test_heading_speed_on_a_circle():
    """1 m/s around a 2 m circle: heading speed 1, world-x speed ~0 over whole laps."""
    dt, v, r = 0.01, 1.0, 2.0
    t = np.arange(0.0, 2 * 2 * np.pi * r / v, dt)  # two laps
    ang = v / r * t
    pos = np.stack([r * np.sin(ang), r * (1 - np.cos(ang)), np.full_like(t, 0.9)], axis=1)
    yaw = ang  # tangent direction
    quat = np.stack([np.cos(yaw / 2), 0 * t, 0 * t, np.sin(yaw / 2)], axis=1)
    along, world_x = heading_speed(pos, quat, dt)
    assert along[1:-1] == pytest.approx(v, rel=1e-3)
    assert abs(world_x.mean()) < 0.01
    feet = np.repeat(pos[:, None], 2, axis=1) * [1, 1, 0]
    m = gait_metrics(feet, pos, quat, dt)
    assert m["yaw_rate_deg_s"] == pytest.approx(np.degrees(v / r), rel=1e-2)
    assert m["yaw_sway_deg"] < 0.01  # a steady turn does not sway
    sway = np.radians(5.0) * np.sin(2 * np.pi * 1.0 * t)  # +-5 deg at 1 Hz on top of the turn
    q2 = np.stack([np.cos((yaw + sway) / 2), 0 * t, 0 * t, np.sin((yaw + sway) / 2)], axis=1)
    m2 = gait_metrics(feet, pos, q2, dt)
    assert m2["yaw_sway_deg"] == pytest.approx(5.0 * np.sin(0.45 * np.pi), rel=0.02)
    assert m2["yaw_rate_deg_s"] == pytest.approx(m["yaw_rate_deg_s"], abs=0.05)


def test_per_cycle_speed():
    feet, base, quat, dt = synthetic_gait(1.0, 0.6, 1.0, 0.1)
    c = kinematic_contact(feet, dt, ContactRule())
    along, _ = heading_speed(base, quat, dt)
    mids, speeds = per_cycle_speed(c, along, dt)
    assert len(speeds) >= 4 and speeds == pytest.approx(1.0, rel=1e-3)


def test_posture_near_limits_and_amplitude():
    t = np.linspace(0, 4 * np.pi, 400)
    q = np.stack([0.3 * np.sin(t), np.full_like(t, 0.99), np.zeros_like(t)], axis=1)
    lo, hi = np.array([-1.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0])
    near = near_limit_fraction(q, lo, hi)
    assert near.tolist() == [0.0, 1.0, 0.0]
    m = posture_metrics(q, ["LARM_JOINT0", "CHEST_JOINT0", "LARM_JOINT1"], lo, hi)
    assert m["near_limit_CHEST"] == 1.0 and m["joints_near_limit_over_20pct"] == 1
    assert m["amplitude_max_rad_LARM"] == pytest.approx(0.3, rel=0.03)


def _limp(left_step_s, right_step_s, speed_m_s=1.0, dt=0.01, cycles=6, yaw=0.0,
          first_frame_swing=False):
    """Alternating touchdowns (the right one right_step_s after the left) with each foot
    planted 0.65 of a cycle where it lands, the body moving at speed_m_s along heading yaw."""
    from hmimic.eval.gait import step_asymmetry

    period = left_step_s + right_step_s
    n = int(round(cycles * period / dt))
    t = np.arange(n) * dt
    heading = np.array([np.cos(yaw), np.sin(yaw)])
    c = np.zeros((n, 2), dtype=bool)
    pos = np.zeros((n, 2, 3))
    for f, first in ((0, 0.0), (1, right_step_s)):  # right touches down right_step_s later
        for k in range(cycles + 1):
            t0 = first + k * period
            on = (t >= t0) & (t < t0 + 0.65 * period)
            c[on, f] = True
            pos[on, f, :2] = (speed_m_s * t0 + 0.3) * heading  # planted where it landed
            swing = (t >= t0 + 0.65 * period) & (t < t0 + period)
            pos[swing, f, :2] = (speed_m_s * t[swing, None] + 0.3) * heading
            pos[swing, f, 2] = 0.1
    if first_frame_swing:  # both feet read as touching down at frame 1
        c[0], c[1:4, 1] = False, True
    return step_asymmetry(c, pos, np.full(n, yaw), dt)


def test_step_asymmetry_reads_a_hand_built_limp():
    """A limp of 0.4 s left steps and 0.6 s right steps at 1 m/s: both symmetry indices are
    |0.4 - 0.6| / 0.5 = 0.4 (the step lengths follow the times); an even gait reads 0, whatever
    its heading; a stand has no steps (NaN)."""
    from hmimic.eval.gait import step_asymmetry

    time_si, length_si = _limp(0.4, 0.6)
    assert time_si == pytest.approx(0.4, abs=0.03)
    assert length_si == pytest.approx(0.4, abs=0.03)
    even = _limp(0.5, 0.5, yaw=1.0)
    assert even[0] == pytest.approx(0.0, abs=0.03) and even[1] == pytest.approx(0.0, abs=0.03)
    # a clip whose first frame reads as swing for both feet (the sole speed's edge) has two
    # touchdowns at frame 1: not a step of 0 s
    edge = _limp(0.5, 0.5, first_frame_swing=True)
    assert edge[0] == pytest.approx(0.0, abs=0.03) and edge[1] == pytest.approx(0.0, abs=0.03)
    stand = step_asymmetry(np.ones((100, 2), dtype=bool), np.zeros((100, 2, 3)),
                           np.zeros(100), 0.01)
    assert np.isnan(stand[0]) and np.isnan(stand[1])
