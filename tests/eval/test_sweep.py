"""The velocity sweep counts each fall once, in the bin of the command scheduled when it fell
(an environment that falls is reset and draws a new command of its own: the recording keeps
the one each step ran under)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hmimic.eval import protocols as P
from hmimic.stages.evaluate import Context

WALKER = Path(__file__).resolve().parents[2] / "models/jaxon-walk"


def test_sweep_bins_each_fall_once_by_the_scheduled_command(data_dir):
    """The walker, with two of four environments told to fold their knees at set moments (3 s
    and 5.5 s into the sweep), so there are falls to count in different bins."""
    ctx = Context(WALKER, None, 12345)
    env = ctx.env(4)
    knees = [ctx.names.index(j) for j in ("LLEG_JOINT3", "RLEG_JOINT3")]
    calls = [0]

    def folding(obs: np.ndarray) -> np.ndarray:
        q = ctx.act(obs)
        t = calls[0] * env.dt
        calls[0] += 1
        for i, at in ((1, 3.0), (3, 5.5)):
            if t >= at:
                q[i, knees] = 2.7
        return q
    res = P.velocity_sweep(env, folding, 0.5, joint_names=ctx.names)
    rec, table = res["recording"], res["table"]
    fell = rec.fell_at[rec.fell_at >= 0]
    assert len(fell) == 2 and (table["falls"] > 0).sum() == 2  # two falls, two bins
    assert table["falls"].sum() == len(fell)
    cmd = np.clip((fell * rec.dt_s - 2.0) * 0.1, 0.0, 0.5)  # the ramp at each fall
    for lo, n in zip(table["bin_m_s"].str.split("-").str[0].astype(float), table["falls"],
                     strict=True):
        assert n == int(((cmd >= lo - 1e-9) & (cmd < lo + 0.25 - 1e-9)).sum())
