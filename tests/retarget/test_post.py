import numpy as np
import pytest

from hmimic.retarget import post
from hmimic.skeleton.rotations import axis_rotation, rotation_angle


def test_linear_resampling_is_exact_on_lines():
    x = np.arange(121, dtype=float)[:, None] * [1.0, -2.0]  # 1 s at 120 fps
    t = post.resample_times(len(x), 120.0, 50.0)
    assert len(t) == 51 and t[-1] == 1.0
    np.testing.assert_allclose(post.resample_linear(x, 120.0, t), t[:, None] * 120 * [1, -2])


def test_rotation_resampling_follows_constant_rate_rotation():
    ang = np.linspace(0, np.pi, 31)  # 30 fps, 0 -> 180 deg about z
    rot = axis_rotation("Z", ang)
    t = post.resample_times(len(rot), 30.0, 50.0)
    got = post.resample_rotations(rot, 30.0, t)
    np.testing.assert_allclose(got, axis_rotation("Z", t * np.pi), atol=1e-9)
    w = post.angular_velocity_world(got, 1 / 50)
    np.testing.assert_allclose(w[:, 2], np.pi, rtol=1e-6)


def test_zero_lag_smoothing_keeps_bounds_and_has_no_lag():
    rng = np.random.default_rng(0)
    x = np.clip(np.cumsum(rng.uniform(-0.1, 0.1, (300, 3)), axis=0), -1, 1)
    y = post.ema_zero_lag(x, 0.3)
    assert y.min() >= -1 and y.max() <= 1
    assert np.max(np.abs(np.diff(y, axis=0))) <= np.max(np.abs(np.diff(x, axis=0))) + 1e-12
    s = np.sin(np.linspace(0, 6 * np.pi, 600))
    lag_causal = np.argmax(np.correlate(post.ema(s, 0.2), s, "full")) - (len(s) - 1)
    lag_zero = np.argmax(np.correlate(post.ema_zero_lag(s, 0.2), s, "full")) - (len(s) - 1)
    assert lag_causal > 0 and lag_zero == 0
    spiky = np.zeros(100)
    spiky[50] = 1.0
    assert post.mean_jerk(post.ema_zero_lag(spiky, 0.4), 0.02) < post.mean_jerk(spiky, 0.02)


def test_ground_offset_and_foot_lock():
    lowest = np.array([0.02, 0.01, 0.03, 0.10, 0.20, 0.05, -0.01])
    contact = np.array([1, 1, 1, 0, 0, 1, 1], dtype=bool)
    off = post.ground_offset(lowest, contact)
    np.testing.assert_allclose((lowest + off)[contact], 0.0)
    assert np.all(lowest + off >= -1e-12)
    sole = np.column_stack([np.linspace(0, 0.1, 7), np.zeros(7), np.full(7, 0.01)])
    corr = post.lock_feet(sole, contact, 0.0)
    locked = sole + corr
    assert np.ptp(locked[:3, 0]) == 0 and np.all(locked[contact, 2] == 0)
    assert np.all(corr[~contact] == 0)
    assert rotation_angle(np.eye(3)) == 0


def test_floor_is_the_stance_band_not_a_crouch_dip():
    """Lowest sole point over a clip: 70 % stance at 0.10 m (+-3 mm), swings up to 0.25 m and
    8 % of frames where a pitched toe dips to 0.04 m (a deep crouch): the floor is the stance."""
    rng = np.random.default_rng(0)
    stance = 0.10 + rng.uniform(-0.003, 0.003, 700)
    swing = rng.uniform(0.12, 0.25, 220)
    dip = rng.uniform(0.035, 0.045, 80)
    z = rng.permutation(np.concatenate([stance, swing, dip]))
    assert post.floor_height(z, 0.02) == pytest.approx(0.097, abs=0.003)
    assert np.percentile(z, 2) < 0.05  # what a low percentile would have taken
    assert post.floor_height(np.full(5, 0.3), 0.02) == 0.3


def test_contact_of_several_points_is_the_lowest_and_slowest():
    """A foot of two points at 50 Hz: the heel rests while the toe comes down (strike), then the
    toe rests while the heel rises (toe-off), then both swing: contact over both halves."""
    dt, n = 0.02, 40
    heel = np.zeros((n, 3))
    toe = np.zeros((n, 3))
    toe[:, 0] = 0.2
    toe[:10, 2] = np.linspace(0.05, 0.0, 10)  # strike: toe lowering, heel at rest
    heel[10:20, 2] = np.linspace(0.0, 0.05, 10)  # toe-off: heel rising, toe at rest
    heel[20:, 0] = toe[20:, 0] = 0.2 + 2.0 * dt * np.arange(1, n - 19)  # swing at 2 m/s
    heel[20:, 2], toe[20:, 2] = 0.15, 0.10
    both = post.contact_labels(np.stack([heel, toe], axis=1), dt, 0.0, 0.04, 0.5)
    assert both[:19].all() and not both[21:].any()
    assert not post.contact_labels(heel, dt, 0.0, 0.04, 0.5)[18:].any()  # heel alone: off


def test_contact_labels_fill_one_frame_swings_and_drop_one_frame_touches():
    z = np.zeros((30, 3))
    z[10, 2] = 0.2  # a one-frame lift inside a stance: chatter
    z[20:, 2] = 0.2
    z[25, 2] = 0.0  # a one-frame touch inside a swing
    c = post.contact_labels(z, 0.02, 0.0, 0.04, 50.0)
    assert c[:20].all() and not c[20:].any()


def test_floor_line_follows_a_tilted_floor_and_keeps_short_clips_level():
    """Stances every 0.5 m of travel on a floor rising 2 cm per metre (about 1 degree), with
    swings between: the fitted floor is the stance height along the clip."""
    s = np.linspace(0.0, 4.0, 200)
    stance = (s % 0.5) < 0.3
    z = 0.02 * s + np.where(stance, 0.0, 0.1 * np.sin(np.pi * ((s % 0.5) - 0.3) / 0.2))
    floor = post.floor_line(z, s, 50, 0.02)
    assert np.max(np.abs(floor - 0.02 * s)) < 0.005
    level = post.floor_line(z[:60], s[:60], 50, 0.02)  # shorter than two windows
    assert np.ptp(level) == 0 and level[0] == post.floor_height(z[:60], 0.02)
    assert np.ptp(post.floor_line(z, s * 0.2, 50, 0.02)) == 0  # under a metre travelled


def test_foot_lock_fades_its_correction_in_and_out():
    sole = np.column_stack([np.linspace(0, 0.3, 20), np.zeros(20), np.full(20, 0.05)])
    contact = np.zeros(20, dtype=bool)
    contact[8:12] = True
    corr = post.lock_feet(sole, contact, 0.0, ramp_frames=3)
    np.testing.assert_allclose((sole + corr)[contact, 2], 0.0)
    for d, w in ((1, 0.75), (2, 0.5), (3, 0.25)):
        np.testing.assert_allclose(corr[8 - d], w * corr[8])
        np.testing.assert_allclose(corr[11 + d], w * corr[11])
    assert np.all(corr[:4] == 0) and np.all(corr[15:] == 0)
    np.testing.assert_array_equal(post.lock_feet(sole, contact, 0.0)[~contact], 0.0)


def test_ground_offset_leaves_out_contacts_the_sole_did_not_reach():
    """A toe-off frame where the sole stayed 5 cm short of the floor: with a reach tolerance
    the offset keeps the stance's value there instead of dropping the pelvis by 5 cm."""
    lowest = np.full(12, -0.10)
    lowest[5] = -0.05
    contact = np.ones(12, dtype=bool)
    naive = post.ground_offset(lowest, contact)
    assert naive[5] == pytest.approx(0.05)
    off = post.ground_offset(lowest, contact, reach_tol_m=0.02)
    np.testing.assert_allclose(off, 0.10)
    assert np.all(lowest + off >= -1e-12)
