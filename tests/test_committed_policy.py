"""The committed JAXON policy behaves as it did before the refactors: same actions and the same
closed-loop physics at the same seed, to 3 decimals, against numbers recorded with the code of
commit 8eef68a (tests/data/committed_policy_golden.json); and it still exports."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hmimic.eval.rollout import constant, record
from hmimic.stages.evaluate import Context

ROOT = Path(__file__).resolve().parents[1]
RUN = ROOT / "models/jaxon-stand"
GOLDEN = json.loads((ROOT / "tests/data/committed_policy_golden.json").read_text())


@pytest.fixture(scope="module")
def ctx(data_dir):
    return Context(RUN, None, 12345)


def test_same_actions_and_same_physics_as_before(ctx):
    obs = np.random.default_rng(0).normal(size=(4, 102)) * 0.3
    np.testing.assert_allclose(ctx.act(obs), GOLDEN["actions_rad"], atol=1e-3)
    env = ctx.env(2)
    rec = record(env, ctx.act, constant((0.6, 0.0, 0.0), 2), 50)
    np.testing.assert_allclose(rec.base_pos_m[-1], GOLDEN["final_base_pos_m"], atol=1e-3)
    np.testing.assert_allclose(rec.base_pos_m[..., 2].mean(0), GOLDEN["mean_base_height_m"],
                               atol=1e-3)
    np.testing.assert_allclose(rec.q[-1], GOLDEN["final_q_rad"], atol=1e-3)
    np.testing.assert_allclose(rec.sole_force_z_n.mean(0), GOLDEN["sole_force_mean_n"], atol=0.5)
    assert rec.base_pos_m[-1, 0, 0] > 0.2  # it did walk forward in that second


def test_the_committed_run_is_read_as_jaxon_with_its_old_config(ctx):
    assert ctx.tp.resolved.spec.name == "JAXON_JVRC"
    assert ctx.cfg.env.sim.gains is not None  # stored JAXON gains: same as the spec's
    for g in ctx.cfg.env.sim.gains:
        spec = ctx.robot.config.actuator_for(g.prefix + "_JOINT0")
        assert (g.kp, g.kd) == (spec.kp, spec.kd)
    w = ctx.cfg.env.rewards  # mu_vel (0.5) x the old env weights, one table now
    assert (w.velocity, w.style, w.action_rate, w.termination) == (0.5, 0.5, -0.005, -2.5)


def test_the_committed_policy_json_matches_a_fresh_export(ctx, tmp_path):
    from hmimic.stages._policy import write_policy_files

    write_policy_files(ctx.tp, tmp_path / "policy", onnx=False)
    fresh = json.loads((tmp_path / "policy.json").read_text())
    committed = json.loads((RUN / "policy.json").read_text())
    for key in ("joint_order", "policy_hz", "initial_state", "observation"):
        assert fresh[key] == committed[key], key
    for key in ("kp", "kd", "effort_limit_nm"):
        np.testing.assert_allclose(fresh["pd"][key], committed["pd"][key], rtol=1e-9)


COMMITTED = sorted(p.parent for p in (ROOT / "models").glob("*/checkpoint.pt")
                   if not p.parent.is_symlink())  # an old name kept as a link: once


@pytest.mark.parametrize("run", COMMITTED, ids=[p.name for p in COMMITTED])
def test_every_committed_policy_loads_and_acts_within_its_limits(run, data_dir):
    """Every checkpoint under models/ stays loadable as code changes (its config migrated, its
    robot resolved, its action mapping read): finite joint targets inside the joint limits."""
    from hmimic.stages._policy import load_policy

    tp = load_policy(run)
    obs = np.random.default_rng(0).normal(size=(3, tp.policy.mean.shape[0])) * 0.3
    q = tp.act(obs)
    assert q.shape == (3, tp.robot.num_actuated) and np.isfinite(q).all()
    assert (q >= tp.robot.q_lower - 1e-6).all() and (q <= tp.robot.q_upper + 1e-6).all()
    assert np.abs(q[0] - q[1]).max() > 1e-4  # it reads its observation
