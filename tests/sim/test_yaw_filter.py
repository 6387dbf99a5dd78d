"""Why r^V's heading term can be low-passed (rewards.yaw_rate_filter_s): measured on the
retargeted CMU walk, a human's own pelvis yaw scores low on the instantaneous term at a zero
yaw command, and far higher once the rate is filtered over about a stride."""

from __future__ import annotations

import numpy as np

from hmimic.io.clip_artifact import read_clip
from hmimic.sim.env_config import RewardConfig
from hmimic.sim.rewards import low_pass, velocity_tracking


def _heading_term(yaw_rate: np.ndarray, tau_s: float, dt_s: float) -> float:
    w, f, out = RewardConfig(), yaw_rate[0], []
    for r in yaw_rate:
        f = low_pass(np.atleast_1d(f), np.atleast_1d(r), dt_s, tau_s)[0]
        _, yaw = velocity_tracking(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros(1),
                                   np.array([f]), w.beta_lin, 1.0, w.lambda_lin, w.lambda_yaw,
                                   w.min_command)
        out.append(yaw[0])
    return float(np.mean(out[50:]))  # after the filter's first second


def test_a_human_walk_scores_low_on_the_instantaneous_heading_term(retargeted):
    df, _ = read_clip(retargeted.parent / "cmu_02_01_walk.parquet")
    dt = float(np.diff(df["time_s"]).mean())
    yaw = df["root_ang_vel_world_z_rad_s"].to_numpy()
    yaw = yaw - yaw.mean()  # its mean turn taken out, as env.reference.straighten does
    assert yaw.std() > 0.3  # the pelvis turns back and forth within each stride
    inst, filtered = _heading_term(yaw, 0.0, dt), _heading_term(yaw, 1.0, dt)
    print(f"heading term of the human walk: instantaneous {inst:.2f}, filtered 1 s "
          f"{filtered:.2f}")
    assert inst < 0.25 and filtered > 0.5
