"""Mirrored reference clips: the joint map from geometry, and the mirrored states put into the
simulator give the mirrored feet (left sole where the right one was, reflected)."""

from __future__ import annotations

import numpy as np

from hmimic.rl.build import with_mirrored
from hmimic.sim.mirror import mirror_clip, mirror_map
from hmimic.stages._sim import load_reference
from tests.sim.poses import sole_error_m


def test_jaxon_mirror_map(sim_model):
    _, model = sim_model
    perm, sign = mirror_map(model)
    names = [model.joint(j).name for j in range(1, model.njnt)]
    pairs = {names[i]: (names[k], s) for i, (k, s) in enumerate(zip(perm, sign, strict=True))}
    assert pairs["LLEG_JOINT3"] == ("RLEG_JOINT3", 1.0)  # knee pitch
    assert pairs["LLEG_JOINT1"] == ("RLEG_JOINT1", -1.0)  # hip roll
    assert pairs["RARM_JOINT0"] == ("LARM_JOINT0", -1.0)  # shoulder yaw
    assert pairs["CHEST_JOINT1"] == ("CHEST_JOINT1", 1.0) and pairs["CHEST_JOINT2"][1] == -1.0
    assert sorted(perm) == list(range(len(perm)))  # a permutation


def test_mirrored_clip_puts_the_feet_where_the_mirror_says(sim_model, retargeted):
    robot, model = sim_model
    perm, sign = mirror_map(model)
    clip = next(c for c in load_reference(retargeted).clips if "walk" in c.name)
    mir = mirror_clip(clip, perm, sign)
    twice = mirror_clip(mir, perm, sign)
    np.testing.assert_allclose(twice.q, clip.q)
    np.testing.assert_allclose(twice.root_quat_wxyz, clip.root_quat_wxyz)
    assert sole_error_m(model, mir) < 1e-6
    lo, hi = model.jnt_range[1:, 0], model.jnt_range[1:, 1]
    assert np.all((mir.q >= lo - 1e-9) & (mir.q <= hi + 1e-9))  # JAXON's limits are symmetric


def test_reference_with_mirrored_copies(sim_model, retargeted):
    from hmimic.sim.env_config import ReferenceConfig

    _, model = sim_model
    plain = load_reference(retargeted, ReferenceConfig())
    both = with_mirrored(load_reference(retargeted, ReferenceConfig()), model)
    assert len(both.clips) == 2 * len(plain.clips)
    assert {c.name for c in both.clips} >= {f"{c.name}_mirror" for c in plain.clips}


def test_g1_mirror_map_with_joints_sharing_an_anchor(data_dir):
    """G1's waist roll and pitch sit at one point: the axis decides which is the mirror."""
    from hmimic.sim.config import SimConfig
    from hmimic.stages._robot import resolve_robot
    from hmimic.stages._sim import load_sim

    _, model, _ = load_sim(resolve_robot("g1", data_dir), SimConfig())
    perm, sign = mirror_map(model)
    names = [model.joint(j).name for j in range(1, model.njnt)]
    pairs = {names[i]: (names[k], s) for i, (k, s) in enumerate(zip(perm, sign, strict=True))}
    assert pairs["waist_pitch_joint"] == ("waist_pitch_joint", 1.0)
    assert pairs["waist_roll_joint"] == ("waist_roll_joint", -1.0)
    assert pairs["left_knee_joint"] == ("right_knee_joint", 1.0)
    assert sorted(perm) == list(range(len(perm)))
