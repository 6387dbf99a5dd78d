"""Reference sampling by frame (duration-weighted, slow frames labelled stand), the reference
mix override, and commands drawn per label with resets in a frame of the same label."""

from __future__ import annotations

import numpy as np
import pytest

from hmimic.sim.commands import CommandSampler
from hmimic.sim.env_config import CommandConfig
from hmimic.sim.reference import ClipArrays, ReferenceMotions, initial_states

N_JOINTS = 3


def _clip(name: str, label: str, speeds: np.ndarray, fps: float = 50.0) -> ClipArrays:
    t = len(speeds)
    vel = np.zeros((t, 3))
    vel[:, 0] = speeds
    pos = np.zeros((t, 3))
    pos[:, 0] = np.cumsum(speeds) / fps
    pos[:, 2] = 0.9
    quat = np.tile([1.0, 0, 0, 0], (t, 1))
    q = np.tile(np.arange(N_JOINTS, dtype=float), (t, 1)) + speeds[:, None]  # marks the speed
    feet = np.zeros((t, 2, 3))
    return ClipArrays(name, label, fps, pos, quat, vel, np.zeros((t, 3)), q, np.zeros_like(q),
                      feet)


def _ref(sampling: str, probs: dict[str, float] | None = None) -> ReferenceMotions:
    clips = [_clip("short", "walk", np.full(100, 1.0)),
             _clip("long", "walk", np.full(300, 1.2)),
             _clip("start_stop", "walk", np.r_[np.zeros(100), np.full(100, 0.8)]),
             _clip("run", "run", np.full(50, 3.0))]
    return ReferenceMotions(clips, probs or {"walk": 0.7, "run": 0.2, "stand": 0.1}, sampling)


def test_frame_sampling_weights_clips_by_duration_and_labels_slow_frames_stand():
    rng = np.random.default_rng(0)
    by_frame, by_clip = _ref("frame"), _ref("clip")
    assert by_frame.labels == ["run", "stand", "walk"]  # stand from the slow frames
    assert by_clip.labels == ["run", "walk"]
    walk = by_frame.labels.index("walk")
    _, qvel, ci = by_frame.sample_states(rng, 6000, np.full(6000, walk))
    names = np.array([by_frame.clips[k].name for k in ci])
    # walking frames: 100 + 300 + ~100 (the moving half of start_stop, edges smoothed)
    assert np.mean(names == "long") == pytest.approx(300 / 500, abs=0.03)
    # no standing frame is sampled as walk, but for the few the 0.5 s smoothing moves across
    # the start of start_stop (at most 12 of its frames); by clip it would be 1/3 x 1/2
    assert np.mean(qvel[:, 0] == 0.0) < 0.03
    _, _, ci = by_clip.sample_states(rng, 6000, np.full(6000, by_clip.labels.index("walk")))
    names = np.array([by_clip.clips[k].name for k in ci])
    assert np.mean(names == "long") == pytest.approx(1 / 3, abs=0.03)  # by count


def test_label_speed_ranges_and_mix_override():
    ref = _ref("frame", {"walk": 1.0, "stand": 1.0})  # run unused
    assert ref.labels == ["stand", "walk"]
    np.testing.assert_allclose(ref.label_p, [0.5, 0.5])
    lo, hi = ref.label_speed_range("walk")
    assert 0.25 <= lo <= 0.85 and hi == pytest.approx(1.2)
    assert ref.label_speed_range("stand") == (0.0, 0.0)
    x = ref.sample_transitions(np.random.default_rng(1), 500, 1)
    assert x[:, 1:4].max() < 3.0  # base velocity feature: no run frame
    # the labelled draw is the same draw, and each label says what its frame holds
    y, lab = ref.sample_labelled_transitions(np.random.default_rng(1), 500, 1)
    np.testing.assert_array_equal(y, x)
    speed = np.linalg.norm(x[:, 1:3], axis=1)
    walk = lab == ref.labels.index("walk")
    assert 0.3 < walk.mean() < 0.7 and speed[walk].mean() > 0.5 > 0.2 > speed[~walk].mean()


def test_reference_commands_follow_the_label_and_resets_start_in_it():
    ref = _ref("frame")
    ranges = {lbl: ref.label_speed_range(lbl) for lbl in ref.labels}
    cfg = CommandConfig(mode="reference", yaw_rate=(0.0, 0.0), max_lin_vel_x=2.5)
    sampler = CommandSampler(cfg, 0.02, ref.labels, ref.label_p, ranges)
    rng = np.random.default_rng(2)
    cmd = np.zeros((3000, 3))
    lab = sampler.sample(rng, cmd, np.arange(3000))
    names = np.array(ref.labels)[lab]
    assert np.all(cmd[names == "stand"] == 0.0)
    walk = cmd[names == "walk", 0]
    assert walk.min() >= ranges["walk"][0] and walk.max() <= ranges["walk"][1]
    assert np.all(cmd[names == "run", 0] == 2.5)  # capped by the curriculum bound
    counts = np.array([np.mean(lab == i) for i in range(len(ref.labels))])
    np.testing.assert_allclose(counts, ref.label_p, atol=0.03)
    qpos, qvel = initial_states(rng, 3000, np.zeros(7 + N_JOINTS), 6 + N_JOINTS, ref, 1.0, lab)
    moving = qvel[:, 0] >= 0.25
    assert np.mean(moving != (names != "stand")) < 0.03  # only the smoothed edge frames
    assert np.all(qvel[names == "run", 0] == 3.0)


def test_reference_mode_without_reference_is_an_error():
    with pytest.raises(ValueError, match="reference"):
        CommandSampler(CommandConfig(mode="reference"), 0.02)


def test_mean_joint_positions_follow_the_mix():
    ref = _ref("frame", {"walk": 1.0})  # walk frames only: q = arange + speed (1.0 / 1.2 / 0.8)
    mean = ref.mean_joint_positions()
    # by duration: 100 frames at 1.0, 300 at 1.2, ~100 at 0.8 (the moving half of start_stop)
    assert abs(mean[0] - (100 * 1.0 + 300 * 1.2 + 100 * 0.8) / 500) < 0.02
    np.testing.assert_allclose(np.diff(mean), 1.0)


def test_extended_equals_building_from_all_clips():
    base = _ref("frame")
    extra = [_clip("extra", "walk", np.full(80, 0.9))]
    ext = base.extended(extra)
    full = ReferenceMotions(base.clips + extra, base.label_probabilities, "frame")
    assert ext.labels == full.labels and np.allclose(ext.label_p, full.label_p)
    for a, b in zip(ext.features + [s for st in ext.states for s in st],
                    full.features + [s for st in full.states for s in st], strict=True):
        np.testing.assert_array_equal(a, b)
    assert base.features[0] is ext.features[0]  # the existing clips are not recomputed
    r1, r2 = np.random.default_rng(5), np.random.default_rng(5)
    np.testing.assert_array_equal(ext.sample_transitions(r1, 50, 2),
                                  full.sample_transitions(r2, 50, 2))


@pytest.mark.parametrize("sampling", ["frame", "clip"])
def test_draws_follow_the_label_mix_and_leave_the_margin(sampling):
    ref = _ref(sampling)
    ci, fr = ref._pick(np.random.default_rng(1), 20000, 10)
    frame_label = np.array([ref.frame_labels[k][f] for k, f in zip(ci, fr, strict=True)])
    for lbl, p in zip(ref.labels, ref.label_p, strict=True):
        if sampling == "frame" or lbl != "walk":  # by clip, the stand frames count as walk
            assert np.mean(frame_label == lbl) == pytest.approx(p, abs=0.015), lbl
    lengths = np.array([len(ref.clips[k].q) for k in ci])
    assert (fr <= lengths - 10).all() and (fr >= 0).all()
