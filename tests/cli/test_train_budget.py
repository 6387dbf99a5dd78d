"""`hmimic train --max-hours`: the run stops after the iteration that reaches the budget of
collect + update time (the time model cards count), with that iteration in the checkpoint; a
resume counts the run's earlier iterations, so a spent budget trains nothing more."""

from __future__ import annotations

import json

import pandas as pd
import torch
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.stages.train import train_hours

runner = CliRunner()
TINY = ["--num-envs", "4", "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[8]",
        "--set",
        "policy.critic_hidden=[8]", "--set", "critic.hidden=[8]", "--set", "critic.batch=8",
        "--set", "runner.checkpoint_every=50", "--set", "critic.buffer_size=1000", "--set",
        "runner.compile=false"]


def _train(index, out, *extra: str) -> dict:
    summ = out.parent / f"{out.name}-summary.json"
    res = runner.invoke(app, ["train", "--index", str(index), "-o", str(out), *extra,
                              "--summary", str(summ)])
    assert res.exit_code == 0, res.output
    return json.loads(summ.read_text())


def test_max_hours_stops_after_the_iteration_that_spends_it(retargeted, tmp_path):
    out = tmp_path / "run"
    one_ms = 1e-3 / 3600
    s = _train(retargeted, out, "--iterations", "40", "--max-hours", f"{one_ms}", *TINY)
    assert s["time_budget_reached"] and s["iterations"] == 1  # any iteration takes > 1 ms
    assert torch.load(out / "checkpoint.pt", weights_only=False)["iteration"] == 1
    m = pd.read_parquet(out / "metrics.parquet")
    assert s["train_hours"] == train_hours(m.to_dict("records")) > one_ms
    again = _train(retargeted, out, "--resume", "--iterations", "5", "--max-hours", f"{one_ms}")
    assert again["time_budget_reached"] and again["iterations"] == 1  # spent: nothing more
    more = _train(retargeted, out, "--resume", "--iterations", "2", "--max-hours", "1")
    assert not more["time_budget_reached"] and more["iterations"] == 3
