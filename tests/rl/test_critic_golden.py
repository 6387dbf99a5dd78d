"""Two tiny training iterations under each critic loss give the metrics recorded before the
losses became objects (tests/data/critic_losses_golden.json, written with
HMIMIC_WRITE_GOLDEN=1 at commit 818ece7, before the refactor): the critic's loss,
its outputs on both sides, the style reward and the PPO losses, to 1e-9. A refactor that moves
a loss's arithmetic or its random draws fails here."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from tests.rl.params import critic_params

GOLDEN = Path(__file__).resolve().parents[1] / "data/critic_losses_golden.json"
KEYS = ("critic/critic_loss", "critic/critic_main", "critic/grad_penalty", "critic/d_ref_mean",
        "critic/d_gen_mean", "critic/accuracy", "critic/heldout_accuracy",
        "reward/style_reward", "ppo/surrogate", "ppo/value_loss", "ppo/kl")
LOSSES = ("bce", "lsgan", "wgan", "wgan-sb")


def _metrics(loss: str, index: Path, out: Path) -> list[dict[str, float]]:
    args = ["train", "--loss", loss, "--iterations", "2", "-o", str(out), "--index", str(index),
            "--num-envs", "4", "--seed", "3", "--set", "runner.steps_per_env=4",
            "--set", "policy.actor_hidden=[16]", "--set", "policy.critic_hidden=[16]",
            "--set", "critic.hidden=[16]", "--set", "critic.batch=16",
            "--set", "critic.buffer_size=1000", "--set", "env.nthread=0", "--set",
            "runner.compile=false"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    df = pd.read_parquet(out / "metrics.parquet")
    return [{k: float(r[k]) for k in KEYS if k in df} for _, r in df.iterrows()]


@pytest.mark.parametrize("loss", LOSSES)
def test_each_loss_trains_as_recorded(loss, retargeted, tmp_path):
    got = _metrics(loss, retargeted, tmp_path / loss)
    if os.environ.get("HMIMIC_WRITE_GOLDEN"):
        data = json.loads(GOLDEN.read_text()) if GOLDEN.is_file() else {}
        GOLDEN.write_text(json.dumps(data | {loss: got}, indent=1) + "\n")
    want = json.loads(GOLDEN.read_text())[loss]
    assert len(got) == len(want) == 2
    for g, w in zip(got, want, strict=True):
        assert set(g) == set(w)
        for k in w:
            assert g[k] == pytest.approx(w[k], rel=1e-9, abs=1e-12), (loss, k)


def test_a_new_loss_is_one_class_and_one_registry_line(monkeypatch):
    """A hinge loss added the way the README says (a CriticLoss subclass, an entry in
    hmimic.rl.critic.LOSSES): the config accepts it and the critic's loss, held-out rates and
    style reward all use it; nothing else names it."""
    import torch

    from hmimic.rl import critic as C
    from tests.rl.params import flat_config

    class Hinge(C._LogitLoss):
        name = "hinge"

        def main(self, d_r, d_g, p):
            return torch.relu(1 - d_r).mean() + torch.relu(1 + d_g).mean()

        def reward(self, d, p):
            return torch.relu(d)

    monkeypatch.setitem(C.LOSSES, "hinge", Hinge())
    assert flat_config(loss="hinge").critic.loss == "hinge"
    torch.manual_seed(0)
    critic = C.MotionCritic(6, (8,))
    ref, gen = torch.randn(32, 6) + 1.0, torch.randn(32, 6) - 1.0
    p = critic_params(loss="hinge", gp_weight=2.0)
    loss, stats = C.critic_loss(critic, ref, gen, p)
    d_r, d_g = critic(ref), critic(gen)
    main = torch.relu(1 - d_r).mean() + torch.relu(1 + d_g).mean()
    assert stats["critic_main"] == pytest.approx(float(main), rel=1e-6)
    assert float(loss) == pytest.approx(float(main) + 1.0 * stats["grad_penalty"], rel=1e-5)
    assert C.heldout_rates(critic, ref, gen, "hinge")["heldout_accuracy"] == \
        pytest.approx(0.5 * float((d_r > 0).float().mean() + (d_g < 0).float().mean()))
    assert torch.equal(C.style_reward(d_r.detach(), p), torch.relu(d_r.detach()))
