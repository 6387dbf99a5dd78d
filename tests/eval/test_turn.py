"""The yaw-tracking protocol: its rates agree with the base orientation's own finite difference
(scipy's rotations, not the protocol's heading code), its line fit with a hand computation, and a
walking policy turns more under a left command than under a right one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from hmimic.eval import protocols as P
from hmimic.stages.evaluate import Context

WALK = Path(__file__).resolve().parents[2] / "models/jaxon-walk"


def test_yaw_fit_by_hand():
    t = pd.DataFrame({"command_m_s": [0.8] * 3 + [0.0] * 2,
                      "command_yaw_deg_s": [-10.0, 0.0, 10.0, 0.0, 0.0],
                      "yaw_rate_deg_s": [-2.0, 3.0, 8.0, 1.0, 3.0]})
    fit = {f["command_m_s"]: f for f in P._yaw_fit(t)}
    assert fit[0.8]["gain"] == pytest.approx(0.5) and fit[0.8]["bias_deg_s"] == pytest.approx(3.0)
    assert fit[0.8]["max_abs_error_deg_s"] == pytest.approx(8.0)  # |-2 - (-10)|
    assert np.isnan(fit[0.0]["gain"]) and fit[0.0]["bias_deg_s"] == pytest.approx(2.0)


def test_turn_rates_match_the_base_orientation_and_follow_the_command(data_dir):
    ctx = Context(WALK, None, 12345)
    yaw = np.radians([-15.0, 15.0])
    res = P.turn_tracking(ctx.env(2), ctx.act, np.array([0.8]), yaw, reps=1)
    rec, (a, b) = res["recording"], res["window"]
    assert list(res["table"]["survived"]) == ["1/1", "1/1"]
    for i in range(2):
        R = Rotation.from_quat(rec.base_quat_wxyz[a:b, i][:, [1, 2, 3, 0]]).as_matrix()  # xyzw
        heading = np.unwrap(np.arctan2(R[:, 1, 0], R[:, 0, 0]))
        rate = np.degrees((heading[-1] - heading[0]) / ((b - a - 1) * rec.dt_s))
        assert res["table"]["yaw_rate_deg_s"][i] == pytest.approx(rate, abs=1e-6)
    left, right = res["table"]["yaw_rate_deg_s"][1], res["table"]["yaw_rate_deg_s"][0]
    assert left > right + 2.0  # it does answer the yaw command (by 8 deg/s when measured)
