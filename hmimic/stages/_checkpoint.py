"""Shared by the stages (not a stage): trainer checkpoint files, their migration, and reading a
trained run's config and robot.

A checkpoint is `checkpoint.pt` (the runner's state dict, a few MB) and, beside it,
`checkpoint.buffer.pt` (the motion critic's policy-transition buffer: large, needed for an exact
resume; a resume without it refills the buffer). Both are written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
from pydantic import ValidationError

from hmimic.errors import InputFileError
from hmimic.io.artifacts import atomic_path, read_json_file
from hmimic.rl.build import adopt_narrower_critic, checkpoint_observation_size
from hmimic.rl.config import TrainConfig, train_config_from_dict
from hmimic.rl.runner import Runner
from hmimic.robot.spec import ResolvedRobot
from hmimic.stages._robot import load_model, robot_for_input, robot_from_record


def buffer_path(path: Path) -> Path:
    return path.with_name(path.stem + ".buffer.pt")


def checkpoint_of(run: Path) -> Path:
    ckpt = run / "checkpoint.pt" if run.is_dir() else run
    if not ckpt.is_file():
        raise InputFileError(ckpt, "no checkpoint (train first, or point at checkpoint.pt)")
    return ckpt


#: what every checkpoint holds (Runner.state_dict); `ac` and `obs_norm` are the policy
REQUIRED = ("ac", "obs_norm", "config", "iteration")


def read_checkpoint(path: Path, device: str = "cpu") -> dict[str, Any]:
    """A checkpoint's contents, checked: a mapping with the runner's fields and a policy
    network (errors name the file and the field)."""
    try:
        s = torch.load(path, map_location=device, weights_only=False)
    except Exception as e:  # noqa: BLE001 (truncated or foreign file)
        raise InputFileError(path, f"not a readable checkpoint ({type(e).__name__})") from None
    if not isinstance(s, dict):
        raise InputFileError(path, f"not an hmimic checkpoint (holds a {type(s).__name__})")
    missing = [k for k in REQUIRED if k not in s]
    if missing:
        raise InputFileError(path, f"not an hmimic checkpoint: no field {missing[0]!r}")
    ac = s["ac"]
    for key in ("actor.0.weight", "critic.0.weight"):
        if not isinstance(ac, dict) or not isinstance(ac.get(key), torch.Tensor):
            raise InputFileError(path, f"field 'ac': no policy weight {key!r}")
    if not isinstance(s["config"], dict):
        raise InputFileError(path, "field 'config': expected a training config mapping")
    return s


def config_from(data: Any, path: Path, field: str = "config") -> TrainConfig:
    """A stored training config (checkpoint or config.json), migrated; errors name the field."""
    if not isinstance(data, dict):
        raise InputFileError(path, f"field {field!r}: expected a training config mapping")
    try:
        return train_config_from_dict(data)
    except ValidationError as e:
        err = e.errors()[0]
        loc = ".".join([field, *(str(x) for x in err["loc"])])
        raise InputFileError(path, f"field {loc!r}: {err['msg']}") from None
    except (AttributeError, TypeError, ValueError) as e:  # migration of a malformed mapping
        raise InputFileError(path, f"field {field!r}: not a training config ({e})") from None


def check_fits_robot(state: dict[str, Any], path: Path, robot: ResolvedRobot) -> None:
    """The checkpoint's robot record and policy size must be those of `robot`."""
    joints = robot.spec.actuated_joints
    num_joints = len(joints) if joints is not None else load_model(robot).num_actuated
    recorded = robot_from_record(state.get("robot"), str(path)) if state.get("robot") else None
    if recorded is not None and not recorded.same_robot(robot.spec):
        raise InputFileError(path, f"field 'robot': a checkpoint of robot "
                             f"{recorded.spec.name!r}, not {robot.spec.name!r}")
    w, obs = state["ac"]["actor.0.weight"], checkpoint_observation_size(state, num_joints)
    if w.ndim != 2 or int(w.shape[1]) != obs:
        raise InputFileError(path, f"field 'ac': the policy takes a {int(w.shape[-1])}-d "
                             f"observation; robot {robot.spec.name!r} ({num_joints} joints) "
                             f"gives {obs}-d: a checkpoint of another robot")


def ranks_path(path: Path) -> Path:
    """Beside a data-parallel run's checkpoint: what each rank owns (hmimic.rl.runner
    `local_state`: its environments, sampling streams, return scaler, replay buffer)."""
    return path.with_name(path.stem + ".ranks.pt")


def save_checkpoint(runner: Runner, path: Path, robot_record: dict[str, Any] | None,
                    ranks: list[dict[str, Any]] | None = None) -> None:
    """The replay buffer (tagged with its iteration) and, for a data-parallel run, every
    rank's own state, then the checkpoint: a kill between them leaves the first newer than
    the checkpoint, which the resume detects and says."""
    data, pos = runner.alg.buffer_state()
    with atomic_path(buffer_path(path)) as tmp:
        torch.save({"iteration": runner.iteration, "data": data, "pos": pos}, tmp)
    if ranks is not None:
        with atomic_path(ranks_path(path)) as tmp:
            torch.save({"iteration": runner.iteration, "ranks": ranks}, tmp)
    state = runner.state_dict() | ({"robot": robot_record} if robot_record else {}) | {
        "world": runner.comm.world}
    with atomic_path(path) as tmp:
        torch.save(state, tmp)


def load_checkpoint(runner: Runner, path: Path, state: dict[str, Any] | None = None) -> bool:
    """Continue from a checkpoint (`state`: its contents, when already read) and its buffer
    when present and of the same iteration: returns whether it was; without it the critic's
    buffer starts empty and the resume is not exact."""
    s = state if state is not None else read_checkpoint(path, runner.cfg.runner.device)
    adopt_narrower_critic(runner, s)
    runner.load_state_dict(s)
    world = int(s.get("world", 1))
    if world != runner.comm.world:
        raise InputFileError(path, f"trained on {world} rank(s); resume it with --nproc "
                             f"{world} (this run has {runner.comm.world})")
    if world > 1:
        if runner.resized_from is not None:
            raise InputFileError(path, f"a data-parallel run of {runner.resized_from} "
                                 "environments per rank resumes with that env.num_envs")
        return _load_rank(runner, path)
    bp = buffer_path(path)
    if not bp.is_file():
        return False
    saved = torch.load(bp, map_location=runner.cfg.runner.device)
    if isinstance(saved, dict):
        if saved["iteration"] != runner.iteration:  # killed between buffer and checkpoint
            return False
        saved = (saved["data"], saved["pos"])
    runner.alg.load_buffer_state(*saved)
    return True


def _load_rank(runner: Runner, path: Path) -> bool:
    """A data-parallel rank's own state from the ranks file, when it is of the checkpoint's
    iteration (else False: the resume is not exact)."""
    rp = ranks_path(path)
    if not rp.is_file():
        return False
    saved = torch.load(rp, map_location=runner.cfg.runner.device, weights_only=False)
    if saved["iteration"] != runner.iteration:
        return False
    runner.load_local_state(saved["ranks"][runner.comm.rank])
    return True


def run_config(run: Path) -> tuple[TrainConfig, dict[str, Any]]:
    """A run's config (migrated to today's schema) and its config.json (or {} without one)."""
    ckpt = checkpoint_of(run)
    cfg_json = ckpt.parent / "config.json"
    saved = read_run_json(cfg_json) if cfg_json.is_file() else {}
    if saved.get("config") is not None:
        return config_from(saved["config"], cfg_json), saved
    return config_from(read_checkpoint(ckpt)["config"], ckpt), saved


def read_run_json(path: Path) -> dict[str, Any]:
    """A run's config.json: {config, robot, meta, ...}; errors name the file and field."""
    saved = read_json_file(path, "run config")
    if not isinstance(saved, dict) or not isinstance(saved.get("config"), dict):
        raise InputFileError(path, "field 'config': missing (not a run's config.json)")
    if not isinstance(saved.get("robot") or {}, dict):
        raise InputFileError(path, "field 'robot': expected an object")
    return saved


def run_robot(run: Path, explicit: ResolvedRobot | None,
              state: dict[str, Any] | None = None) -> ResolvedRobot:
    """The robot a run was trained on (recorded in its checkpoint and config.json; runs from
    before the robot spec: JAXON); an explicit --robot must be the same robot."""
    ckpt = checkpoint_of(run)
    s = state if state is not None else read_checkpoint(ckpt)
    record = s.get("robot")
    if record is None and (ckpt.parent / "config.json").is_file():
        record = read_run_json(ckpt.parent / "config.json").get("robot")
    return robot_for_input(explicit, robot_from_record(record, str(ckpt)), str(ckpt))
