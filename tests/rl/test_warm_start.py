"""`hmimic train --init-from`: a new run from another run's networks. Where the action mapping
changes (scale, offset), the warm-started policy must command the same joint targets with the
same spread in radians; counters restart; the lineage is recorded; sizes must match."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.errors import InputFileError
from hmimic.rl.networks import ActorCritic
from hmimic.rl.warm_start import mapping_changed, remap_actions

TINY = ["--envs", "4", "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[16]",
        "--set",
        "policy.critic_hidden=[16]", "--set", "critic.hidden=[8]", "--set", "critic.batch=8",
        "--set", "critic.buffer_size=1000", "--iterations", "1"]


def test_remap_keeps_the_joint_targets_and_their_spread():
    torch.manual_seed(0)
    ac = ActorCritic(12, 5, (16, 16), (16,), 0.2, init="orthogonal")
    with torch.no_grad():
        for p in ac.actor.parameters():
            p.add_(0.3 * torch.randn_like(p))  # a trained-looking, non-trivial actor
    obs = torch.randn(64, 12)
    off_old, off_new = np.linspace(-0.5, 0.5, 5), np.array([0.1, -0.2, 0.7, 0.0, 0.3])
    before = torch.as_tensor(off_old, dtype=torch.float32) + 0.25 * ac.actor(obs)
    std_before = 0.25 * ac.log_std.exp()
    remap_actions(ac, 0.25, off_old, 0.5, off_new)
    after = torch.as_tensor(off_new, dtype=torch.float32) + 0.5 * ac.actor(obs)
    torch.testing.assert_close(after, before, atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(0.5 * ac.log_std.exp(), std_before)
    assert mapping_changed(0.25, off_old, 0.5, off_old)
    assert not mapping_changed(0.25, off_old, 0.25, off_old.copy())
    assert not mapping_changed(0.25, off_old, np.full(5, 0.25), off_old)  # number = vector

    # per-joint scales (action_scale_by=effort): the same targets, joint by joint
    scale_q = np.array([0.1, 0.7, 0.3, 0.05, 0.5])
    remap_actions(ac, 0.5, off_new, scale_q, off_old)
    back = torch.as_tensor(off_old, dtype=torch.float32) + torch.as_tensor(
        scale_q, dtype=torch.float32) * ac.actor(obs)
    torch.testing.assert_close(back, before, atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(torch.as_tensor(scale_q, dtype=torch.float32)
                               * ac.log_std.exp(), std_before)


def _train(args):
    res = CliRunner().invoke(app, ["train", *args])
    assert res.exit_code == 0, res.output
    return res


def test_init_from_starts_a_new_run_with_the_same_policy(urdf, retargeted, tmp_path):
    from hmimic.stages._policy import evaluation_env, load_policy
    from hmimic.stages.train import warm_start

    src = tmp_path / "src"
    _train(["--index", str(retargeted), *TINY, "-o", str(src)])
    new = tmp_path / "new"
    res = _train(["--index", str(retargeted), *TINY, "--init-from", str(src), "--set",
                  "policy.action_scale=0.5", "--set", "policy.action_offset=reference_mean", "-o",
                  str(new)])
    assert "warm start from" in res.output
    saved = json.loads((new / "config.json").read_text())
    assert saved["init_from"]["iteration"] == 1 and saved["init_from"]["actions_remapped"]
    assert "init_from" in saved["meta"]["inputs"]
    assert torch.load(new / "checkpoint.pt", weights_only=False)["iteration"] == 1  # restarted

    # at the warm start itself (before any update) the targets are the source policy's
    from hmimic.rl.config import nest_flat
    from hmimic.stages._sim import build_runner
    from hmimic.stages.train import resolve_config

    cfg = resolve_config("demo", None, {"env": {"num_envs": 4}},
                         nest_flat({"steps_per_env": 4, "actor_hidden": [16],
                                    "critic_hidden": [16], "motion_critic_hidden": [8],
                                    "critic_batch": 8, "buffer_size": 1000,
                                    "action_scale": 0.5, "action_offset": "reference_mean"}))
    runner = build_runner(cfg, None, retargeted)
    state = torch.load(src / "checkpoint.pt", weights_only=False)
    warm_start(runner, src / "checkpoint.pt", state, refill=False)
    tp = load_policy(src)
    env = evaluation_env(tp, 4, 0)
    env.reset()
    obs = env.observe()
    with torch.no_grad():
        a = runner.alg.ac.actor(runner.alg.obs_norm(torch.as_tensor(obs, dtype=torch.float32)))
    got = np.clip(runner.action_offset_q + 0.5 * a.numpy(), env.q_lo, env.q_hi)
    np.testing.assert_allclose(got, tp.act(obs), atol=1e-5)


def test_init_from_refuses_other_network_sizes_and_resume(urdf, retargeted, tmp_path):
    src = tmp_path / "src"
    _train(["--index", str(retargeted), *TINY, "-o", str(src)])
    bad = CliRunner().invoke(app, ["train", "--index", str(retargeted), *TINY, "--set",
                                   "policy.actor_hidden=[24]", "--init-from", str(src), "-o",
                                   str(tmp_path / "b")])
    assert bad.exit_code == 2 and "--init-from" in bad.output and "networks differ" in bad.output
    assert not (tmp_path / "b").exists()
    both = CliRunner().invoke(app, ["train", "--index", str(retargeted), *TINY, "--resume",
                                    "--init-from", str(src), "-o", str(src)])
    assert both.exit_code == 2 and "give one" in both.output


def test_the_motion_critic_is_taken_over_only_under_the_same_loss(urdf, retargeted, tmp_path):
    """A wgan-sb critic's scores are not bce logits: a loss comparison from one warm start
    starts each other loss's critic afresh, and the lineage says so; so does a critic that
    reads another input (conditioned on the motion label)."""
    from hmimic.rl.config import nest_flat
    from hmimic.stages._sim import build_runner
    from hmimic.stages.train import resolve_config, warm_start

    src = tmp_path / "src"
    _train(["--index", str(retargeted), *TINY, "--loss", "wgan-sb", "-o", str(src)])
    state = torch.load(src / "checkpoint.pt", weights_only=False)
    sets = {"steps_per_env": 4, "actor_hidden": [16], "critic_hidden": [16],
            "motion_critic_hidden": [8], "critic_batch": 8, "buffer_size": 1000}
    got = {}
    label = {"critic_condition": "label", "env": {"commands": {"mode": "reference"}}}
    for loss, keep in (("wgan-sb", True), ("bce", True), ("wgan-sb", False), ("label", True)):
        torch.manual_seed(1)  # both fresh critics start from the same draw
        extra = label if loss == "label" else {}
        flags = nest_flat({"env": {"num_envs": 4}, "loss": "wgan-sb" if extra else loss})
        runner = build_runner(resolve_config("demo", None, flags,
                                             nest_flat({**sets, "warm_start_critic": keep,
                                                        **extra})),
                              None, retargeted)
        fresh = {k: v.clone() for k, v in runner.alg.critic.state_dict().items()}
        lineage = warm_start(runner, src / "checkpoint.pt", state, refill=False)
        after = runner.alg.critic.state_dict()
        same_as_src = all(torch.equal(after[k], state["critic"][k]) for k in after)
        unchanged = all(torch.equal(after[k], fresh[k]) for k in after)
        got[loss, keep] = (lineage, same_as_src, unchanged)
    lin, same_as_src, _ = got["wgan-sb", True]
    assert lin["critic_taken"] and "critic" in lin["taken"] and same_as_src
    for key, why in ((("bce", True), "under wgan-sb"), (("wgan-sb", False), "warm_start_critic"),
                     (("label", True), "another input")):  # a label-conditioned critic
        lin, same_as_src, unchanged = got[key]  # a fair loss comparison: every critic fresh
        assert not lin["critic_taken"] and "critic" not in lin["taken"]
        assert unchanged and not same_as_src and "motion critic fresh" in lin["note"]
        assert why in lin["note"] and "ac" in lin["taken"]  # the policy is still taken over


def test_the_model_card_lineage_follows_every_warm_start_back_to_scratch(tmp_path, monkeypatch):
    """Each run counts up to the iteration the next one took over (a source trained on after
    the warm start does not inflate the budget); a source that is not here ends the chain."""
    import pandas as pd

    from hmimic.eval.card import lineage_table
    from hmimic.stages._card import lineage_rows

    def _lineage_table(run, saved):  # the card's table of the run's lineage rows
        return lineage_table(lineage_rows(run, saved))

    def run(name: str, iterations: int, init_from: dict | None) -> None:
        d = tmp_path / name
        d.mkdir()
        it = np.arange(1, iterations + 1)
        pd.DataFrame({"iteration": it, "samples": it * 100, "collect_s": np.full(iterations, 30.0),
                      "update_s": np.full(iterations, 6.0)}).to_parquet(d / "metrics.parquet")
        (d / "config.json").write_text(json.dumps(
            {"config": {}, **({"init_from": init_from} if init_from else {})}))

    monkeypatch.chdir(tmp_path)
    run("scratch", 300, None)  # 300 iterations, of which the next run took 200
    run("mid", 100, {"checkpoint": "scratch/checkpoint.pt", "iteration": 200, "samples": 20000})
    run("top", 50, {"checkpoint": "mid/checkpoint.pt", "iteration": 100, "samples": 10000})
    rows = lineage_rows(Path("top"), json.loads(Path("top/config.json").read_text()))
    assert [(r["run"], r["iterations"], r["samples"]) for r in rows] == [
        ("top", 50, 5000), ("mid", 100, 10000), ("scratch", 200, 20000)]
    assert [r["training_h"] for r in rows] == pytest.approx([0.5, 1.0, 2.0])  # 36 s per iter
    table = _lineage_table(Path("top"), json.loads(Path("top/config.json").read_text()))
    assert table[-1] == "| total | | 35,000 | 3.50 |"
    run("orphan", 10, {"checkpoint": "gone/checkpoint.pt", "iteration": 7, "samples": 700})
    rows = lineage_rows(Path("orphan"), json.loads(Path("orphan/config.json").read_text()))
    assert rows[-1]["missing"] and rows[-1]["samples"] == 700 and len(rows) == 2
    table = _lineage_table(Path("orphan"), json.loads(Path("orphan/config.json").read_text()))
    assert table[-1] == "| total | | 1,700 | 0.10 + the missing source's |"
    # a kept model's lineage frozen before its parents leave the tree (issue 40): the card and
    # the budget still read the whole chain, from the file, and the total is unchanged
    import shutil

    from hmimic.stages._card import freeze_lineage

    run("next", 20, {"checkpoint": "top/checkpoint.pt", "iteration": 50, "samples": 5000})
    freeze_lineage(Path("top"))
    shutil.rmtree("mid")
    shutil.rmtree("scratch")
    rows = lineage_rows(Path("next"), json.loads(Path("next/config.json").read_text()))
    assert [(r["run"], r["iterations"], r.get("frozen", False)) for r in rows] == [
        ("next", 20, False), ("top", 50, False), ("mid", 100, True), ("scratch", 200, True)]
    table = _lineage_table(Path("next"), json.loads(Path("next/config.json").read_text()))
    assert table[-1] == "| total | | 37,000 | 3.70 |"
    run("mid", 100, {"checkpoint": "scratch/checkpoint.pt", "iteration": 200, "samples": 20000})
    (tmp_path / "mid" / "config.json").write_text("{not json")  # a damaged source: one line
    with pytest.raises(InputFileError, match=r"mid.config\.json"):
        lineage_rows(Path("top"), json.loads(Path("top/config.json").read_text()))


def test_warm_start_std_raises_the_noise_and_keeps_the_mean(urdf, retargeted, tmp_path):
    """warm_start_std: every joint's action std at least the floor after the warm start, the
    larger ones and the actor's mean untouched (issue 39: the walker's legs had shrunk to
    0.04-0.06, which pinned the KL rule's rate at lr_min)."""
    from hmimic.rl.config import nest_flat
    from hmimic.rl.warm_start import raise_std
    from hmimic.stages._sim import build_runner
    from hmimic.stages.train import resolve_config, warm_start

    src = tmp_path / "src"
    _train(["--index", str(retargeted), *TINY, "-o", str(src)])
    state = torch.load(src / "checkpoint.pt", weights_only=False)
    state["ac"]["log_std"][:3] = float(np.log(0.05))
    state["ac"]["log_std"][3:] = float(np.log(0.5))
    tiny = {"steps_per_env": 4, "actor_hidden": [16], "critic_hidden": [16],
            "motion_critic_hidden": [8], "critic_batch": 8, "buffer_size": 1000}
    cfg = resolve_config("demo", None, {"env": {"num_envs": 4}},
                         nest_flat(tiny | {"warm_start_std": 0.2}))
    runner = build_runner(cfg, None, retargeted)
    lineage = warm_start(runner, src / "checkpoint.pt", state, refill=False)
    std = runner.alg.ac.log_std.exp().detach().numpy()
    np.testing.assert_allclose(std[:3], 0.2, rtol=1e-6)
    np.testing.assert_allclose(std[3:], 0.5, rtol=1e-6)
    assert "action std raised to at least 0.2" in lineage["note"]
    for k, v in runner.alg.ac.actor.state_dict().items():  # the mean: the source's
        np.testing.assert_array_equal(v.numpy(), state["ac"][f"actor.{k}"].numpy())
    ac = ActorCritic(2, 2, (4,), (4,), init_std=0.01)
    assert raise_std(ac, 0.1) == pytest.approx([0.1, 0.1])


def test_init_from_appends_a_gait_clock_to_the_observation(urdf, retargeted, tmp_path):
    """A clockless run warm-started into a cadence clock: the actor's and value function's
    first layers gain the clock's two zero columns (hmimic.rl.warm_start.widen_observation,
    its arithmetic tested in tests/sim/test_gait_cadence.py); reordering the terms is refused."""
    src = tmp_path / "src"
    _train(["--index", str(retargeted), *TINY, "-o", str(src)])
    new = tmp_path / "new"
    res = _train(["--index", str(retargeted), *TINY, "--init-from", str(src), "--set",
                  "env.gait.cadence=[[0.3,1.1,0.58],[2.4,0.78,0.23]]", "-o", str(new)])
    saved = json.loads((new / "config.json").read_text())
    assert "observation widened by 2 entries" in saved["init_from"]["note"], res.output
    old_w = torch.load(src / "checkpoint.pt", weights_only=False)["ac"]["actor.0.weight"]
    new_w = torch.load(new / "checkpoint.pt", weights_only=False)["ac"]["actor.0.weight"]
    assert new_w.shape[1] == old_w.shape[1] + 2
    bad = CliRunner().invoke(app, ["train", "--index", str(retargeted), *TINY, "--init-from",
                                   str(src), "--set", "env.observations=[command_vx_vy_m_s_yaw_"
                                   "rad_s,base_ang_vel_base_rad_s,projected_gravity_base,"
                                   "joint_pos_rad,joint_vel_rad_s,last_action_rad]", "-o",
                                   str(tmp_path / "b")])
    assert bad.exit_code == 2 and "may only append terms" in bad.output
