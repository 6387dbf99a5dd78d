"""The standing-under-pushes protocol: it counts the pushes an episode took (a fixed 1 s
interval gives a hand-countable schedule) and lists each kick with the fall it caused, a kick
far beyond the standard pushes fells the robot shortly after a push, and the committed
standing policy survives short standard runs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hmimic.eval import protocols as P
from hmimic.eval.stats import wilson_interval
from hmimic.stages._policy import evaluation_env
from hmimic.stages.evaluate import Context

STAND = Path(__file__).resolve().parents[2] / "models/jaxon-stand"


def _run(ctx: Context, n: int, velocity: float, seconds: float) -> dict:
    pushes = {"pushes": True, "push_interval_s": (1.0, 1.0), "push_velocity_m_s": velocity}
    return P.stand_under_pushes(evaluation_env(ctx.tp, n, 7, randomization=pushes), ctx.act,
                                seconds=seconds)


def test_stand_protocol_counts_pushes_and_times_falls(data_dir):
    ctx = Context(STAND, None, 7)
    soft = _run(ctx, 2, 0.05, 4.5)  # kicks at 1, 2, 3 and 4 s
    assert soft["survival"] == 1.0 and list(soft["table"]["pushes"]) == [4, 4]
    assert soft["table"]["fell_s"].isna().all()
    assert soft["pushes"] == {"interval_s": [1.0, 1.0], "max_per_axis_m_s": 0.05}
    hard = _run(ctx, 2, 3.0, 4.5)  # up to 3 m/s per axis: far past any recovery
    t = hard["table"]
    assert hard["survival"] < 1.0
    for r in (soft, hard):  # the interval brackets the rate, and is the two survivors' of two
        lo, hi = r["survival_ci95"]
        assert lo <= r["survival"] <= hi
        k = int(r["table"]["fell_s"].isna().sum())
        assert (lo, hi) == wilson_interval(k, 2)
    fell = t.dropna(subset=["fell_s"])
    assert (fell["pushes"] >= 1).all()  # a push came before every fall, none counted after
    assert (fell["since_push_s"] < 2.0).all() and (fell["since_push_s"] >= 0).all()
    assert np.all(fell["fell_s"] >= fell["pushes"] * 1.0 - 1e-9)
    _check_push_table(soft, 0.05)
    _check_push_table(hard, 3.0)


def _check_push_table(res: dict, v: float) -> None:
    """One row per counted kick, its velocity change inside the drawn square, and the fall
    (if any) charged to the environment's last kick, at the episode table's time since it."""
    pt, t = res["push_table"], res["table"]
    assert list(pt.groupby("env").size().reindex(t["env"], fill_value=0)) == list(t["pushes"])
    assert (pt[["dv_x_m_s", "dv_y_m_s"]].abs() <= v).all().all()
    assert np.allclose(pt["dv_m_s"], np.hypot(pt["dv_x_m_s"], pt["dv_y_m_s"]))
    steps = pt.groupby("env")["steps_after"].sum().reindex(t["env"], fill_value=0)
    assert (steps.to_numpy() <= t["steps"].to_numpy()).all()  # kicks' steps within the episode's
    gaps = pt["t_s"].diff()[pt["env"].diff() == 0].to_numpy()
    assert gaps == pytest.approx(np.ones(len(gaps)))  # the fixed 1 s interval
    for _, row in t.iterrows():
        mine = pt[pt["env"] == row["env"]]
        if np.isnan(row["fell_s"]):
            assert not mine["fell_after"].any()
        else:
            assert list(mine["fell_after"]) == [False] * (len(mine) - 1) + [True]
            assert mine["fall_after_s"].iloc[-1] == pytest.approx(row["since_push_s"])


def test_swings_are_counted_by_hand():
    """dt 0.02 s: a 5-step lift counts, a 2-step one (0.04 s) is too short, one from the
    window's first step or not set down inside it does not count."""
    f = np.full((20, 2), 300.0)
    f[3:8, 0] = 0.0  # a swing of 0.1 s from step 3
    f[9:11, 0] = 0.0  # 0.04 s
    f[0:4, 1] = 0.0  # lifted when the window opens
    f[15:, 1] = 0.0  # still in the air at its end
    f[12:16, 0] = 5.0  # below the loaded threshold: a lift from step 12 (0.08 s)
    assert P.swings(f, 0.02) == [3, 12]


def test_standard_pushes_are_the_training_default():
    from hmimic.sim.env_config import RandomizationConfig

    rc = RandomizationConfig()
    assert P.STANDARD_PUSHES["push_interval_s"] == tuple(rc.push_interval_s)
    assert P.STANDARD_PUSHES["push_velocity_m_s"] == pytest.approx(rc.push_velocity_m_s)
