"""Shared by the stages (not a stage): trainer checkpoint files, their migration, and reading a
trained run's config and robot.

A checkpoint is `checkpoint.pt` (the runner's state dict, a few MB) and, beside it,
`checkpoint.buffer.pt` (the motion critic's policy-transition buffer: large, needed for an exact
resume; a resume without it refills the buffer). Both are written atomically."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import torch

from hmimic.errors import InputFileError
from hmimic.io.artifacts import atomic_path
from hmimic.rl.config import TrainConfig, train_config_from_dict
from hmimic.rl.networks import widen_first_layer
from hmimic.rl.runner import Runner
from hmimic.robot.spec import ResolvedRobot
from hmimic.stages._robot import robot_for_input, robot_from_record


def buffer_path(path: Path) -> Path:
    return path.with_name(path.stem + ".buffer.pt")


def checkpoint_of(run: Path) -> Path:
    ckpt = run / "checkpoint.pt" if run.is_dir() else run
    if not ckpt.is_file():
        raise InputFileError(ckpt, "no checkpoint (train first, or point at checkpoint.pt)")
    return ckpt


def read_checkpoint(path: Path, device: str = "cpu") -> dict[str, Any]:
    try:
        return torch.load(path, map_location=device, weights_only=False)
    except Exception as e:  # noqa: BLE001 (truncated or foreign file)
        raise InputFileError(path, f"not a readable checkpoint ({type(e).__name__})") from None


def save_checkpoint(runner: Runner, path: Path, robot_record: dict[str, Any] | None) -> None:
    """The replay buffer (tagged with its iteration), then the checkpoint: a kill between the
    two leaves a buffer newer than the checkpoint, which the resume detects and says."""
    data, pos = runner.alg.buffer_state()
    with atomic_path(buffer_path(path)) as tmp:
        torch.save({"iteration": runner.iteration, "data": data, "pos": pos}, tmp)
    state = runner.state_dict() | ({"robot": robot_record} if robot_record else {})
    with atomic_path(path) as tmp:
        torch.save(state, tmp)


def _adopt_narrower_critic(runner: Runner, s: dict[str, Any]) -> None:
    """A checkpoint whose value function saw only the observation, loaded into a privileged
    critic: its first layer gets zero columns for the new inputs (the same function), and
    Adam's moments for that weight get zero columns too."""
    ac = runner.alg.ac
    key = "critic.0.weight"
    names = [n for n, _ in ac.named_parameters()]
    in_dim = int(ac.state_dict()[key].shape[1])
    if not widen_first_layer(s["ac"], key, in_dim):
        return
    moments = s["opt"]["state"].get(names.index(key), {})
    for m in ("exp_avg", "exp_avg_sq"):
        if m in moments:
            widen_first_layer(moments, m, in_dim)


def load_checkpoint(runner: Runner, path: Path) -> bool:
    """Continue from a checkpoint (and its buffer when present and of the same iteration:
    returns whether it was; without it the critic's buffer starts empty and the resume is not
    exact)."""
    s = read_checkpoint(path, runner.cfg.device)
    _adopt_narrower_critic(runner, s)
    if "metrics" in s:  # checkpoints before 0.1.0+: the history was stored inside
        runner.metrics = s["metrics"]
    runner.load_state_dict(s)
    bp = buffer_path(path)
    if not bp.is_file():
        return False
    saved = torch.load(bp, map_location=runner.cfg.device)
    if isinstance(saved, dict):
        if saved["iteration"] != runner.iteration:  # killed between buffer and checkpoint
            return False
        saved = (saved["data"], saved["pos"])
    runner.alg.load_buffer_state(*saved)
    return True


def run_config(run: Path) -> tuple[TrainConfig, dict[str, Any]]:
    """A run's config (migrated to today's schema) and its config.json (or {} without one)."""
    ckpt = checkpoint_of(run)
    cfg_json = ckpt.parent / "config.json"
    saved = json.loads(cfg_json.read_text()) if cfg_json.is_file() else {}
    data = saved.get("config") or read_checkpoint(ckpt)["config"]
    return train_config_from_dict(data), saved


def run_robot(run: Path, explicit: ResolvedRobot | str | Path | None,
              state: dict[str, Any] | None = None) -> ResolvedRobot:
    """The robot a run was trained on (recorded in its checkpoint and config.json; runs from
    before the robot spec: JAXON); an explicit --robot must be the same robot."""
    ckpt = checkpoint_of(run)
    s = state if state is not None else read_checkpoint(ckpt)
    record = s.get("robot")
    if record is None and (ckpt.parent / "config.json").is_file():
        record = json.loads((ckpt.parent / "config.json").read_text()).get("robot")
    return robot_for_input(explicit, robot_from_record(record, str(ckpt)), str(ckpt))
