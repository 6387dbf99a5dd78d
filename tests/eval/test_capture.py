"""The no-step push bound: edge distances of hand-drawn polygons, the LIP scaling, the share of
uniform pushes within a square support by hand, kicks split at the bound by hand, and the
stand pose's support from MuJoCo against a mass-weighted sum of body centres and the sole
boxes' own sizes."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from hmimic.eval.capture import edge_distance, falls_by_bound, fraction_within, no_step_push_bound
from hmimic.sim.model import sole_geoms, stand_qpos, stand_support
from hmimic.stages._policy import load_policy

BOX = np.array([[0.1, 0.05], [0.1, -0.05], [-0.1, 0.05], [-0.1, -0.05]])
DIRS = np.radians([0.0, 90.0, 180.0, 45.0])


def test_edge_distance_of_a_box_by_hand():
    d = edge_distance(np.zeros(2), BOX, DIRS)
    assert d == pytest.approx([0.1, 0.05, 0.1, 0.05 / np.sin(np.pi / 4)])
    off = edge_distance(np.array([0.02, 0.0]), BOX, np.radians([0.0, 180.0]))
    assert off == pytest.approx([0.08, 0.12])
    with pytest.raises(ValueError, match="outside"):
        edge_distance(np.array([0.2, 0.0]), BOX, DIRS)


def test_bound_scales_with_the_pendulum_frequency():
    b = no_step_push_bound(np.array([0.0, 0.0, 1.0]), BOX, DIRS[:1])
    assert b[0] == pytest.approx(0.1 * np.sqrt(9.81))
    low = no_step_push_bound(np.array([0.0, 0.0, 0.26]), BOX, DIRS[:1], floor_z_m=0.01)
    assert low[0] == pytest.approx(0.1 * np.sqrt(9.81 / 0.25))


def test_share_of_uniform_pushes_within_a_square_support():
    # a square of half side a: the bound along u is w0 a / max(|cos|, |sin|), so the accepted
    # pushes are the square |vx|, |vy| <= w0 a; with w0 a = 0.25 and pushes of +-0.5 per axis
    # a quarter of them pass
    h = 1.0
    a = 0.25 / np.sqrt(9.81 / h)
    sq = np.array([[a, a], [a, -a], [-a, a], [-a, -a]])
    assert fraction_within(np.array([0.0, 0.0, h]), sq, 0.5) == pytest.approx(0.25, abs=0.005)
    assert fraction_within(np.array([0.0, 0.0, h]), sq, 0.2) == 1.0


def test_kicks_split_at_the_bound_by_hand():
    share = np.array([0.2, 0.6, 0.9, 1.0, 1.1, 1.3, 2.0])
    fell = np.array([False, False, True, False, True, True, True])
    out = falls_by_bound(share, fell)
    assert out["within"] == {"pushes": 4, "falls": 1, "fall_rate": 0.25}
    assert out["beyond"] == {"pushes": 3, "falls": 3, "fall_rate": 1.0}
    bins = {(b["share_from"], b["share_to"]): (b["pushes"], b["falls"]) for b in out["bins"]}
    assert bins == {(0.0, 0.5): (1, 0), (0.5, 0.75): (1, 0), (0.75, 1.0): (2, 1),
                    (1.0, 1.25): (1, 1), (1.25, None): (2, 2)}
    none = falls_by_bound(share[:1], fell[:1])
    assert none["beyond"] == {"pushes": 0, "falls": 0, "fall_rate": None}


def test_kicks_answered_by_a_step_are_counted_by_hand():
    share = np.array([0.2, 0.9, 1.1, 1.3, 2.0])
    fell = np.array([False, True, False, True, True])
    stepped = np.array([True, False, True, True, False])
    out = falls_by_bound(share, fell, stepped_after=stepped)
    assert out["within"] == {"pushes": 2, "falls": 1, "fall_rate": 0.5, "stepped": 1,
                             "stepped_falls": 0}
    assert out["beyond"] == {"pushes": 3, "falls": 2, "fall_rate": 2 / 3, "stepped": 2,
                             "stepped_falls": 1}
    assert [b["stepped"] for b in out["bins"]] == [1, 0, 0, 1, 1]


def test_stand_support_of_the_committed_jaxon(data_dir):
    tp = load_policy(Path(__file__).resolve().parents[2] / "models/jaxon-stand")
    q0 = stand_qpos(tp.model, tp.robot.stand_q())
    com, pts = stand_support(tp.model, q0)
    d = mujoco.MjData(tp.model)
    d.qpos[:] = q0
    mujoco.mj_forward(tp.model, d)
    m = tp.model.body_mass
    assert com == pytest.approx((m[:, None] * d.xipos).sum(0) / m.sum(), abs=1e-9)
    left, right = sole_geoms(tp.model)
    for gs, side in ((left, pts[: 4 * len(left)]), (right, pts[4 * len(left):])):
        g = gs[0]
        assert tp.model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
        span = side.max(0) - side.min(0)  # the stand pose's soles are level and face +x
        assert span == pytest.approx(2 * tp.model.geom_size[g][:2], abs=2e-3)
    bound = no_step_push_bound(com, pts, np.radians([0.0, 180.0]))
    assert 0.2 < bound[1] < bound[0] < 0.6  # the heel is nearer the CoM than the toe


def test_report_and_card_print_the_split_as_counted():
    from hmimic.stages.protocols import PROTOCOLS

    _stand_lines = PROTOCOLS["stand"].card
    from hmimic.stages.protocols.common import bound_bins, bound_split

    fb = falls_by_bound(np.array([0.2, 0.9, 1.1]), np.array([False, True, True]))
    assert bound_split(fb) == ("1 of 2 kicks (50%) within the no-step bound, "
                               "1 of 1 kicks (100%) beyond it")
    bins = bound_bins(fb["bins"])
    assert list(bins["kick / no-step bound"]) == ["0-0.5", "0.5-0.75", "0.75-1", "1-1.25",
                                                  "> 1.25"]
    assert list(bins["fall rate"]) == ["0%", "-", "100%", "100%", "-"]
    stand = {"survival": 0.5, "episodes": 2, "seconds": 20.0, "falls_by_bound": fb,
             "pushes": {"interval_s": [4.0, 8.0], "max_per_axis_m_s": 0.5}}
    assert _stand_lines(stand)[-1] == "- stand, falls after a kick: " + bound_split(fb)
    assert _stand_lines(stand)[0].startswith("- stand: 50 % of 2 episodes")  # an older summary
    stand["survival_ci95"] = [0.0945, 0.9055]
    assert _stand_lines(stand)[0].startswith("- stand: 50 % (95 % interval 9 % to 91 %) of 2 ")
    fb = falls_by_bound(np.array([0.2, 1.1, 1.3]), np.array([False, False, True]),
                        stepped_after=np.array([False, True, True]))
    assert bound_split(fb).endswith("; 2 of the kicks beyond it answered by a step")
    bins = bound_bins(fb["bins"])
    assert list(bins["stepped"]) == [0, 0, 0, 1, 1]
    assert list(bins["falls after a step"]) == [0, 0, 0, 0, 1]
