"""Every kept policy behaves as it did before this stop's changes: the same actions on fixed
observations and the same 2 s of closed-loop physics (environment 0 nominal, environment 1
randomised) at seed 12345, against numbers recorded at commit 4c84887 (before issues 39-40's
work; jaxon-all-gaits, iteration 22,779 since stop 47, at commit efc8677, whose code also
reproduced the previous checkpoint's numbers recorded at d024cd5, which trained that one;
tests/data/kept_policies_golden.json; identical to the last bit when recorded). A refactor
that moves any of them fails here."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hmimic.eval.rollout import constant, record
from hmimic.stages.evaluate import Context

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = json.loads((ROOT / "tests/data/kept_policies_golden.json").read_text())


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_kept_policy_acts_and_moves_as_before(name, data_dir):
    g = GOLDEN[name]
    ctx = Context(ROOT / "models" / name, None, 12345)
    env = ctx.env(2)
    obs = np.random.default_rng(0).normal(size=(4, env.observe().shape[1])) * 0.3
    np.testing.assert_allclose(ctx.act(obs), g["actions_rad"], atol=1e-6)
    rec = record(env, ctx.act, constant((g["command_m_s"], 0.0, 0.0), 2), 100)
    np.testing.assert_allclose(rec.base_pos_m[-1], g["final_base_pos_m"], atol=1e-6)
    np.testing.assert_allclose(rec.base_pos_m[..., 2].mean(0), g["mean_base_height_m"],
                               atol=1e-6)
    np.testing.assert_allclose(rec.q[-1], g["final_q_rad"], atol=1e-6)
    np.testing.assert_allclose(rec.sole_force_z_n.mean(0), g["sole_force_mean_n"], atol=1e-4)
