"""Runner: determinism, save/load/resume, reference sampling, and `hmimic train` end to end."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.rl.runner import Runner
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.stages._checkpoint import load_checkpoint, save_checkpoint
from hmimic.stages._sim import load_reference
from tests.rl.params import flat_config

TINY = {"steps_per_env": 4, "actor_hidden": (32, 32), "critic_hidden": (32, 32),
        "motion_critic_hidden": (32,), "critic_batch": 16, "buffer_size": 1000,
        "epochs": 1, "minibatches": 2, "env": EnvConfig(num_envs=4, nthread=0)}


def _runner(sim_model, retargeted, **kw):
    robot, m = sim_model
    cfg = flat_config(**(TINY | kw))
    ref = load_reference(retargeted)
    env = VecEnv(m, cfg.env, robot.stand_q(), ref, cfg.runner.seed)
    return Runner(env, ref, cfg, robot.stand_q())


def _strip(ms):
    return [{k: v for k, v in m.items() if not k.endswith("_s")} for m in ms]


def test_same_seed_same_metrics(sim_model, retargeted):
    a, b = _runner(sim_model, retargeted), _runner(sim_model, retargeted)
    ma = [a.train_iteration() for _ in range(2)]
    mb = [b.train_iteration() for _ in range(2)]
    assert _strip(ma) == _strip(mb)
    c = _runner(sim_model, retargeted, seed=1)
    assert _strip([c.train_iteration()])[0] != _strip(ma[:1])[0]


def test_resume_continues_exactly(sim_model, retargeted, tmp_path):
    a = _runner(sim_model, retargeted)
    a.train_iteration()
    save_checkpoint(a, tmp_path / "ck.pt", None)
    ref = [a.train_iteration() for _ in range(2)]
    b = _runner(sim_model, retargeted)
    load_checkpoint(b, tmp_path / "ck.pt")
    got = [b.train_iteration() for _ in range(2)]
    assert _strip(got) == _strip(ref)


def test_reference_sampling_follows_label_probabilities(retargeted):
    ref = load_reference(retargeted)
    rng = np.random.default_rng(0)
    _, _, clip_ids = ref.sample_states(rng, 20000)
    labels = np.array([ref.clips[i].label for i in clip_ids])
    for lab, p in zip(ref.labels, ref.label_p, strict=True):
        assert np.mean(labels == lab) == pytest.approx(p, abs=0.015)
    assert ref.sample_transitions(rng, 8, 1).shape == (8, 156)


@pytest.mark.parametrize("loss", ["bce", "lsgan", "wgan", "wgan-sb"])
def test_train_cli_two_tiny_iterations(loss, urdf, retargeted, tmp_path):
    out, summ = tmp_path / "run", tmp_path / "s.json"
    args = ["train", "--loss", loss, "--iterations", "2", "-o", str(out), "--robot", str(urdf),
            "--index", str(retargeted), "--summary", str(summ), "--num-envs", "4",
            "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[32,32]",
            "--set", "policy.critic_hidden=[32,32]", "--set", "critic.hidden=[32]",
            "--set", "critic.batch=16", "--set", "env.nthread=0"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    s = json.loads(summ.read_text())
    assert s["iterations"] == 2 and s["samples"] == 2 * 4 * 4 and s["samples_per_s"] > 0
    # the final line's two rates: the bar's (collect + update) and the wall clock's, named
    m = pd.read_parquet(out / "metrics.parquet")
    assert s["samples_per_s_learning"] == pytest.approx(32 / (m["collect_s"] + m["update_s"])
                                                        .sum())
    assert s["samples_per_s_learning"] >= s["samples_per_s"]
    assert "collecting and updating (the bar's)" in res.output
    assert (out / "checkpoint.pt").is_file() and (out / "metrics.parquet").is_file()
    assert "critic/d_ref_mean" in s["final"] and "reward/vel_lin" in s["final"]
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    tb = EventAccumulator(str(out / "tensorboard"))
    tb.Reload()
    grad_pen = tb.Scalars("critic/grad_penalty")
    assert [e.step for e in grad_pen] == [1, 2]
    assert grad_pen[-1].value == pytest.approx(s["final"]["critic/grad_penalty"], rel=1e-6)
    bad = CliRunner().invoke(app, args[:1] + ["--loss", "hinge", "-o", str(tmp_path / "x"),
                                              "--index", str(retargeted)])
    assert bad.exit_code == 2 and "loss" in bad.output


def test_export_and_evaluate_a_tiny_run(urdf, retargeted, tmp_path):
    out = tmp_path / "run"
    res = CliRunner().invoke(app, [
        "train", "--iterations", "1", "-o", str(out), "--robot", str(urdf), "--index",
        str(retargeted), "--num-envs", "4", "--set", "runner.steps_per_env=4",
        "--set", "policy.actor_hidden=[32,32]", "--set", "policy.critic_hidden=[32,32]",
        "--set", "critic.hidden=[32]", "--set", "critic.batch=16"])
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(app, ["export", str(out), "--robot", str(urdf), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "onnx_max_abs_diff" in res.output
    import torch

    pol = torch.jit.load(str(out / "policy.ts"))
    layout = json.loads((out / "policy.json").read_text())
    assert layout["observation"]["size"] == 102 and len(layout["joint_order"]) == 31
    assert pol(torch.zeros(2, 102)).shape == (2, 31)
    rep = tmp_path / "report"
    res = CliRunner().invoke(app, ["evaluate", str(out), "--robot", str(urdf), "--index",
                                   str(retargeted), "--envs", "2", "--push-reps", "1", "--max",
                                   "0.5", "-o", str(rep), "--summary", str(tmp_path / "e.json")])
    assert res.exit_code == 0, res.output
    ev = json.loads((tmp_path / "e.json").read_text())
    assert set(ev) >= {"sweep", "gait", "push", "stairs", "sim2sim", "meta"}
    assert len(ev["push"]["stand"]) == 8 * 9 and len(ev["stairs"]) == 4
    assert {r["setup"] for r in ev["sim2sim"]["table"]} >= {"training", "timestep 1 ms"}
    assert all(not r["path"].startswith("/") for r in ev["meta"]["inputs"].values())
    text = (rep / "report.md").read_text()
    for part in ("Velocity sweep", "Gait vs the human reference", "Push recovery", "stairs",
                 "Sim-to-sim", "sweep.png", "push_stand.png"):
        assert part in text
    assert (rep / "sweep.png").stat().st_size > 5000 and (rep / "w1.parquet").is_file()
    bad = CliRunner().invoke(app, ["evaluate", str(out), "--robot", str(urdf), "--protocol",
                                   "dance", "-o", str(tmp_path / "r2")])
    assert bad.exit_code == 2 and "dance" in bad.output
    cmp = CliRunner().invoke(app, ["evaluate", "--compare", str(out), str(out), "-o",
                                   str(tmp_path / "cmp")])
    assert cmp.exit_code == 0, cmp.output
    assert "wgan-sb" in (tmp_path / "cmp" / "compare.md").read_text()
    assert (tmp_path / "cmp" / "compare.png").stat().st_size > 5000
    notes = tmp_path / "notes.md"
    notes.write_text("Trained as a test of {run}.")
    res = CliRunner().invoke(app, ["card", str(out), "-e", str(rep), "--notes", str(notes)])
    assert res.exit_code == 0, res.output
    text = (out / "MODEL_CARD.md").read_text()
    assert "Final metrics" in text and f"Trained as a test of {out}." in text
    assert (out / "evaluation" / "summary_report.json").is_file()
    # the card's evaluation lines are the report's measured numbers, with its seed
    cells = [r for r in ev["push"]["stand"] if r["magnitude_m_s"] <= 0.5 + 1e-9]
    bad = sum(r["survival"] < 0.95 for r in cells)
    assert f"seed {ev['meta']['config']['seed']}" in text
    assert f"- push matrix (stand): {bad} of {len(cells)} cells up to 0.5 m/s" in text
    assert f"| {ev['sweep']['table'][0]['bin_m_s']} | " in text
    res = CliRunner().invoke(app, ["card", str(out), "-e", str(tmp_path)])
    assert res.exit_code == 2 and "no summary.json" in res.output
    assert (out / "learning_curve.png").stat().st_size > 5000


def test_cli_resume_keeps_the_history_outside_the_checkpoint(urdf, retargeted, tmp_path):
    import pandas as pd
    import torch

    out = tmp_path / "run"
    args = ["train", "--iterations", "2", "-o", str(out), "--robot", str(urdf), "--index",
            str(retargeted), "--num-envs", "4", "--set", "runner.steps_per_env=4",
            "--set", "policy.actor_hidden=[32]", "--set", "policy.critic_hidden=[32]",
            "--set", "critic.hidden=[32]", "--set", "critic.batch=16",
            "--set", "env.nthread=0"]
    assert CliRunner().invoke(app, args).exit_code == 0
    first = pd.read_parquet(out / "metrics.parquet")
    again = ["train", "--iterations", "1", "-o", str(out), "--robot", str(urdf), "--index",
             str(retargeted), "--resume", "--set", "env.commands.stand_prob=0.5"]
    res = CliRunner().invoke(app, again)
    assert res.exit_code == 0, res.output
    df = pd.read_parquet(out / "metrics.parquet")
    assert df["iteration"].tolist() == [1, 2, 3]
    pd.testing.assert_frame_equal(df.iloc[:2], first)  # the earlier rows survive unchanged
    assert "metrics" not in torch.load(out / "checkpoint.pt", weights_only=False)
    saved = json.loads((out / "config.json").read_text())
    assert saved["config"]["env"]["commands"]["stand_prob"] == 0.5
    assert saved["resumed_with"] == [{"env": {"commands": {"stand_prob": 0.5}}}]


def test_non_finite_loss_rolls_back_to_the_last_checkpoint(sim_model, retargeted, tmp_path,
                                                           monkeypatch):
    import torch

    from hmimic.rl import algorithm as alg_mod

    r = _runner(sim_model, retargeted, checkpoint_every=2)
    saved = []
    real = alg_mod.critic_loss
    calls = {"n": 0}

    def flaky(*args, **kwargs):
        calls["n"] += 1
        loss, stats = real(*args, **kwargs)
        if calls["n"] == 3 * r.cfg.critic.updates:  # poison the third iteration once
            loss = loss * torch.tensor(float("nan"))
        return loss, stats

    monkeypatch.setattr(alg_mod, "critic_loss", flaky)
    r.learn(4, on_checkpoint=lambda run: saved.append(run.iteration))
    assert saved == [2, 4]  # the stage writes the file at these points
    events = [m for m in r.metrics if "event" in m]
    assert len(events) == 1 and events[0]["iteration"] == 2
    assert "critic loss is not finite" in events[0]["event"]
    rows = [m["iteration"] for m in r.metrics if "event" not in m]
    assert rows == [1, 2, 3, 4] and r.iteration == 4  # iteration 3 redone after the rollback
    assert all(np.isfinite(v) for m in r.metrics if "event" not in m
               for v in m.values() if isinstance(v, float))


def test_a_persistent_nan_stops_after_three_rollbacks(sim_model, retargeted, tmp_path,
                                                     monkeypatch):
    import torch

    from hmimic.rl import algorithm as alg_mod

    r = _runner(sim_model, retargeted, checkpoint_every=1)
    r.learn(1)
    real = alg_mod.critic_loss

    def poisoned(*args, **kwargs):
        loss, stats = real(*args, **kwargs)
        return loss * torch.tensor(float("nan")), stats

    monkeypatch.setattr(alg_mod, "critic_loss", poisoned)
    with pytest.raises(FloatingPointError, match="critic loss"):
        r.learn(2)
    assert [m["iteration"] for m in r.metrics if "event" in m] == [1, 1, 1]


def test_a_plain_critic_checkpoint_widens_into_a_privileged_critic(sim_model, retargeted,
                                                                   tmp_path):
    import torch

    plain = _runner(sim_model, retargeted, privileged_critic=False)
    plain.train_iteration()
    save_checkpoint(plain, tmp_path / "ck.pt", None)
    priv = _runner(sim_model, retargeted, privileged_critic=True)
    load_checkpoint(priv, tmp_path / "ck.pt")
    o = torch.randn(5, 102)
    extra = torch.randn(5, 78)  # whatever the new inputs are, the value is unchanged at first
    with torch.no_grad():
        torch.testing.assert_close(priv.alg.ac.value(torch.cat([o, extra], -1)),
                                   plain.alg.ac.value(o))
    w = priv.alg.ac.state_dict()["critic.0.weight"]
    assert w.shape[1] == 180 and float(w[:, 102:].abs().max()) == 0.0
    m = priv.train_iteration()  # Adam's padded moments fit the wider weight
    assert np.isfinite(m["ppo/value_loss"])
    assert float(priv.alg.ac.state_dict()["critic.0.weight"][:, 102:].abs().max()) > 0.0


def test_config_precedence_is_the_same_everywhere(tmp_path):
    """defaults < preset < --config < explicit flags < --set (one resolver)."""
    from hmimic.retarget.config import RetargetConfig
    from hmimic.stages._config import resolve
    from hmimic.stages.train import resolve_config

    f = tmp_path / "c.yaml"
    f.write_text("critic: {loss: bce}\nrunner: {seed: 7}\nppo: {learning_rate: 1.0e-3}\n"
                 "env: {num_envs: 8}\n")
    cfg = resolve_config("paper", f, {"critic": {"loss": "wgan"}, "runner": {"seed": None}},
                         {"ppo": {"learning_rate": 2e-4}})
    assert cfg.critic.loss == "wgan"  # the explicit flag beats the file
    assert cfg.runner.seed == 7  # a flag not given does not count
    assert cfg.ppo.learning_rate == 2e-4  # --set beats everything
    assert cfg.policy.actor_hidden == (1024, 512, 256) and cfg.env.num_envs == 8  # preset, file
    f.write_text("fps: 30\n")
    assert resolve(RetargetConfig, config_file=f, flags={"fps": None}).fps == 30
    assert resolve(RetargetConfig, config_file=f, flags={"fps": 50.0}).fps == 50
    f.write_text("no_such_field: 1\n")
    with pytest.raises(Exception, match="c.yaml: field 'no_such_field'"):
        resolve(RetargetConfig, config_file=f)


def test_train_refuses_an_index_of_another_robot(retargeted, tmp_path):
    res = CliRunner().invoke(app, ["train", "--index", str(retargeted), "--robot", "g1",
                                   "--iterations", "1", "-o", str(tmp_path / "r")])
    assert res.exit_code == 2
    assert "made for robot 'JAXON_JVRC' (31 joints), but --robot is 'unitree_g1'" in res.output
    assert not (tmp_path / "r").exists()


def test_clips_must_be_at_the_policy_rate(sim_model, retargeted):
    from hmimic.errors import HmimicError
    from hmimic.sim.config import SimConfig
    from hmimic.stages._sim import policy_rate_hz

    env = EnvConfig(sim=SimConfig(substeps=2))  # 100 Hz policy, 50 Hz clips
    with pytest.raises(HmimicError, match=r"\.parquet.* at 50 Hz.* at 100 Hz.*--fps 100"):
        load_reference(retargeted, None, policy_rate_hz(env))


def test_train_refuses_to_overwrite_a_run_and_bad_counts(urdf, retargeted, tmp_path):
    out = tmp_path / "run"
    args = ["train", "--index", str(retargeted), "--num-envs", "4", "--set",
            "runner.steps_per_env=4",
            "--set", "policy.actor_hidden=[8]", "--set", "policy.critic_hidden=[8]", "--set",
            "critic.hidden=[8]", "--set", "critic.batch=8", "-o", str(out)]
    assert CliRunner().invoke(app, args + ["--iterations", "1"]).exit_code == 0
    before = (out / "checkpoint.pt").read_bytes()
    again = CliRunner().invoke(app, args + ["--iterations", "1"])
    assert again.exit_code == 2 and "already holds a run" in again.output
    assert (out / "checkpoint.pt").read_bytes() == before  # untouched
    for bad in (["--iterations", "0"], ["--iterations", "-1"], ["--num-envs", "0"]):
        res = CliRunner().invoke(app, args + bad)
        assert res.exit_code == 2, bad
    tiny = CliRunner().invoke(app, args + ["--num-envs", "1", "--set", "ppo.minibatches=4",
                                           "-o", str(tmp_path / "r2")])
    assert tiny.exit_code == 2 and "need at least 2 samples each" in tiny.output


def test_index_probabilities_cover_the_labels_present(tmp_path):
    from hmimic.errors import HmimicError
    from hmimic.stages.retarget import present_label_probabilities

    man = {"stand": 0.15, "walk": 0.35, "squat_walk": 0.2, "run": 0.3}
    p, dropped = present_label_probabilities(man, [{"label": "walk"}, {"label": "stand"}])
    assert dropped == ["run", "squat_walk"]
    assert p == pytest.approx({"stand": 0.3, "walk": 0.7})
    with pytest.raises(HmimicError, match="no motion clip"):
        present_label_probabilities(man, [{"label": "stand"}])


def test_ctrl_c_stops_after_a_whole_iteration_and_saves_it(retargeted, tmp_path):
    import signal
    import subprocess
    import sys
    import time

    import torch

    out = tmp_path / "run"
    summ = tmp_path / "s.json"
    cmd = [sys.executable, "-m", "hmimic.cli.main", "train", "--index", str(retargeted),
           "--num-envs", "4", "--iterations", "100000", "-o", str(out), "--set",
           "runner.steps_per_env=4",
           "--summary", str(summ),
           "--set", "policy.actor_hidden=[8]", "--set", "policy.critic_hidden=[8]", "--set",
           "critic.hidden=[8]", "--set", "critic.batch=8", "--set",
           "runner.checkpoint_every=100000"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 90
    while not (out / "config.json").is_file() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(6.0)  # some iterations (on a loaded machine too), far from the end, no checkpoint
    p.send_signal(signal.SIGINT)
    text, _ = p.communicate(timeout=60)
    assert p.returncode == 0, text
    assert "interrupted: stopped after iteration" in text
    it = int(text.split("stopped after iteration ")[1].split(",")[0])
    state = torch.load(out / "checkpoint.pt", weights_only=False)
    assert state["iteration"] == it and 0 < it < 100000
    import pandas as pd

    assert list(pd.read_parquet(out / "metrics.parquet")["iteration"]) == list(range(1, it + 1))
    s = json.loads(summ.read_text())  # the rate of the samples run, not of the 100000 asked for
    assert s["samples"] == it * 16 and s["samples_per_s"] == pytest.approx(it * 16 / s["wall_s"])


def test_a_resume_without_the_replay_buffer_says_it_is_not_exact(retargeted, tmp_path):
    out = tmp_path / "run"
    args = ["train", "--index", str(retargeted), "--num-envs", "4", "--iterations", "1", "-o",
            str(out), "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[8]",
                "--set",
            "policy.critic_hidden=[8]", "--set", "critic.hidden=[8]", "--set", "critic.batch=8",
            "--set", "critic.buffer_size=1000"]
    assert CliRunner().invoke(app, args).exit_code == 0
    (out / "checkpoint.buffer.pt").unlink()
    res = CliRunner().invoke(app, args + ["--resume"])
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.split())
    assert "buffer was refilled by" in text and "so this resume is not exact" in text
    steps = int(text.split("refilled by ")[1].split()[0])
    assert steps == -(-1000 // 4)  # buffer_size 1000 (the minimum) over 4 environments


def test_a_resume_with_more_environments_keeps_the_learning_state(retargeted, tmp_path):
    """env.num_envs may change on a resume (more samples per update): the networks, optimisers
    and normalisers carry over, the environments start afresh, and the note says so."""
    import torch

    out = tmp_path / "run"
    args = ["train", "--index", str(retargeted), "--iterations", "1", "-o", str(out),
            "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[8]",
            "--set", "policy.critic_hidden=[8]", "--set", "critic.hidden=[8]",
            "--set", "critic.batch=8", "--set", "critic.buffer_size=1000"]
    assert CliRunner().invoke(app, args + ["--num-envs", "4"]).exit_code == 0
    before = torch.load(out / "checkpoint.pt", weights_only=False)
    res = CliRunner().invoke(app, args + ["--resume"]
                             + ["--set", "env.num_envs=6"])
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.split())
    assert "ran 4 environments, this resume 6" in text and "not exact" in text
    after = torch.load(out / "checkpoint.pt", weights_only=False)
    assert after["iteration"] == 2 and after["samples"] == before["samples"] + 6 * 4
    assert after["ep_len"].shape == (6,) and after["return_scaler"]["ret"].shape == (6,)
    assert after["return_scaler"]["count"] > before["return_scaler"]["count"]
    saved = json.loads((out / "config.json").read_text())
    assert saved["config"]["env"]["num_envs"] == 6


def test_a_warm_start_may_run_another_number_of_environments(retargeted, tmp_path):
    """--init-from a run of 4 environments into one of 6: the return scaler's statistics are
    taken over, its per-environment returns start at 0 (they were another env's)."""
    import torch

    args = ["train", "--index", str(retargeted), "--iterations", "1",
            "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[8]",
            "--set", "policy.critic_hidden=[8]", "--set", "critic.hidden=[8]",
            "--set", "critic.batch=8", "--set", "critic.buffer_size=1000"]
    src, dst = tmp_path / "src", tmp_path / "dst"
    assert CliRunner().invoke(app, args + ["-o", str(src), "--num-envs", "4"]).exit_code == 0
    res = CliRunner().invoke(app, args + ["-o", str(dst), "--num-envs", "6",
                                          "--init-from", str(src)])
    assert res.exit_code == 0, res.output
    before = torch.load(src / "checkpoint.pt", weights_only=False)["return_scaler"]
    after = torch.load(dst / "checkpoint.pt", weights_only=False)["return_scaler"]
    assert after["ret"].shape == (6,) and after["count"] > before["count"]
