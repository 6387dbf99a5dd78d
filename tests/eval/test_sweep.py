"""The velocity sweep counts each fall once, in the bin of the command scheduled when it fell
(an environment that falls is reset and draws a new command of its own: the recording keeps
the one each step ran under)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hmimic.eval import protocols as P
from hmimic.stages.evaluate import Context

G1_RUN = Path(__file__).resolve().parents[2] / "models/g1-walk"  # an early policy: it falls


def test_sweep_bins_each_fall_once_by_the_scheduled_command(data_dir):
    ctx = Context(G1_RUN, None, 12345)
    res = P.velocity_sweep(ctx.env(4), ctx.act, 0.5, joint_names=ctx.names)
    rec, table = res["recording"], res["table"]
    fell = rec.fell_at[rec.fell_at >= 0]
    assert len(fell) > 0  # the test needs falls
    assert table["falls"].sum() == len(fell)
    cmd = np.clip((fell * rec.dt_s - 2.0) * 0.1, 0.0, 0.5)  # the ramp at each fall
    for lo, n in zip(table["bin_m_s"].str.split("-").str[0].astype(float), table["falls"],
                     strict=True):
        assert n == int(((cmd >= lo - 1e-9) & (cmd < lo + 0.25 - 1e-9)).sum())
