"""Unitree G1 through the whole pipeline (issue 14's CI smoke path): bind -> retarget one clip
-> two training iterations -> export -> a short evaluation, nothing assuming JAXON."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from hmimic.cli.main import app

TINY = ["--envs", "4", "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[16]",
        "--set",
        "policy.critic_hidden=[16]", "--set", "critic.hidden=[16]", "--set", "critic.batch=16",
        "--set", "runner.compile=false"]


def _ok(args: list[str]) -> str:
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    return res.output


def test_g1_bind_retarget_train_export_evaluate(walk_bvh, tmp_path):
    binding = tmp_path / "walk.binding.json"
    _ok(["bind", str(walk_bvh), "--robot", "g1", "-o", str(binding), "--no-plot"])
    assert json.loads(binding.read_text())["robot"]["name"] == "unitree_g1"
    rt = tmp_path / "rt"
    _ok(["retarget", str(walk_bvh), "--binding", str(binding), "-o", str(rt), "--keep-flagged",
         "--stand-seconds", "1", "--summary", str(tmp_path / "rt.json")])
    rep = json.loads((tmp_path / "rt.json").read_text())
    assert rep[0]["joint_limit_violations"] == 0 and rep[0]["key_joint_err_mean_m"] < 0.04
    run = tmp_path / "run"
    _ok(["train", "--index", str(rt / "index.json"), "--iterations", "2", "-o", str(run), *TINY])
    out = _ok(["export", str(run), "-o", str(tmp_path / "exp")])
    layout = json.loads((tmp_path / "exp" / "policy.json").read_text())
    assert layout["observation"]["size"] == 96 and len(layout["joint_order"]) == 29
    assert "onnx_max_abs_diff" in out
    _ok(["evaluate", str(run), "--protocol", "sweep", "--envs", "2", "--max", "0.2", "-o",
         str(tmp_path / "ev"), "--summary", str(tmp_path / "ev.json")])
    ev = json.loads((tmp_path / "ev.json").read_text())
    assert "sweep" in ev and ev["meta"]["inputs"]["robot_model"]["path"].endswith(".xml")
