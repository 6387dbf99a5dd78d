"""Stage `train`: build env + reference motions, run PPO with the motion critic, write
checkpoints, metrics (Parquet) and a summary; resume from the run folder."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.errors import ConfigError, InputFileError
from hmimic.io.artifacts import atomic_path, make_meta, write_json
from hmimic.rl.actions import saved_scale_q
from hmimic.rl.config import PRESETS, TrainConfig, migrate_train_config
from hmimic.rl.distributed import Comm, from_env, rank_device
from hmimic.rl.runner import Runner
from hmimic.robot.spec import ResolvedRobot
from hmimic.stages._checkpoint import (
    check_fits_robot,
    checkpoint_of,
    config_from,
    load_checkpoint,
    read_checkpoint,
    read_run_json,
    save_checkpoint,
)
from hmimic.stages._config import resolve
from hmimic.stages._files import locked_output
from hmimic.stages._robot import load_model, robot_for_input, robot_from_record, robot_record
from hmimic.stages._sim import build_runner, index_robot


def resolve_config(preset: str, config_file: Path | None, flags: dict[str, Any],
                   sets: dict[str, Any] | None = None) -> TrainConfig:
    """defaults < preset < --config file < explicit flags < --set (hmimic.stages._config)."""
    if preset not in PRESETS:
        raise ConfigError(f"--preset: unknown {preset!r}; valid: {', '.join(PRESETS)}")
    return resolve(TrainConfig, preset=PRESETS[preset], config_file=config_file, flags=flags,
                   sets=sets, source="train config")


def write_metrics(run: Runner, out: Path) -> None:
    """metrics.parquet (one row per iteration); events such as rollbacks in events.json."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = [m for m in run.metrics if "event" not in m]
    table = pa.Table.from_pandas(pd.DataFrame(rows), preserve_index=False)
    info = {"schema": {"name": "hmimic.train_metrics", "version": 1},
            "config": run.cfg.model_dump(mode="json")}
    table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                           b"hmimic": json.dumps(info).encode()})
    with atomic_path(out / "metrics.parquet") as tmp:
        pq.write_table(table, tmp)
    events = [m for m in run.metrics if "event" in m]
    if events:
        write_json(out / "events.json", events)


class TensorBoardLog:
    """Every numeric metric of every iteration as a TensorBoard scalar in RUN/tensorboard/
    (`tensorboard --logdir models/`); the step is the iteration."""

    def __init__(self, out: Path):
        from torch.utils.tensorboard import SummaryWriter

        self.writer = SummaryWriter(str(out / "tensorboard"))

    def log(self, m: dict[str, Any]) -> None:
        step = int(m["iteration"])
        for k, v in m.items():
            if k != "iteration" and isinstance(v, int | float):
                self.writer.add_scalar(k, float(v), step)

    def flush(self) -> None:
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()


def read_metrics(out: Path) -> list[dict[str, Any]]:
    """The history written by `write_metrics` (rows and events, in iteration order)."""
    rows: list[dict[str, Any]] = []
    if (out / "metrics.parquet").is_file():
        df = pd.read_parquet(out / "metrics.parquet")
        rows = [{k: v for k, v in r.items() if pd.notna(v)} for r in df.to_dict("records")]
    if (out / "events.json").is_file():
        rows += json.loads((out / "events.json").read_text())
    return sorted(rows, key=lambda m: m["iteration"])


def _resumed_config(out: Path, resume_overrides: dict[str, Any] | None,
                    lead: bool = True) -> TrainConfig:
    """The run's stored config (migrated), with a curriculum step's overrides on top."""
    if not (out / "checkpoint.pt").is_file():
        raise ConfigError(f"--resume: no checkpoint in {out}")
    saved = read_run_json(out / "config.json")
    try:
        data = migrate_train_config(saved["config"])
    except (AttributeError, TypeError, ValueError) as e:  # a malformed stored config
        raise InputFileError(out / "config.json", f"field 'config': not a training config "
                             f"({e})") from None
    cfg = resolve(TrainConfig, base=data, sets=resume_overrides, source=str(out / "config.json"))
    if resume_overrides and lead:
        saved.setdefault("resumed_with", []).append(resume_overrides)
        saved["config"] = cfg.model_dump(mode="json")
        write_json(out / "config.json", saved)
    return cfg


def train_robot(index: Path, explicit: ResolvedRobot | None) -> ResolvedRobot:
    """The index's robot; an explicit --robot must be the same one."""
    return robot_for_input(explicit, index_robot(index), str(index))


def check_output(out: Path, resume: bool) -> None:
    """The run folder's refusals, before anything is printed or built: a resume needs a
    checkpoint; a new run needs a folder without one."""
    ckpt = out / "checkpoint.pt"
    if resume and not ckpt.is_file():
        raise ConfigError(f"--resume: no checkpoint in {out}")
    if not resume and ckpt.is_file():
        raise ConfigError(f"{out} already holds a run (checkpoint.pt): --resume continues "
                          "it; give another -o for a new run")


@locked_output("out", "train")
def _robot_and_state(out: Path, cfg: TrainConfig, robot_ref: ResolvedRobot | None,
                     index: Path, resume: bool, init_from: Path | None
                     ) -> tuple[ResolvedRobot, dict[str, Any] | None]:
    """The run's robot and the checkpoint state it starts from (its own on a resume, the
    source's on a warm start, None from scratch), all checked before the simulator is built."""
    ckpt = out / "checkpoint.pt"
    if resume:
        saved_robot = read_run_json(out / "config.json").get("robot")
        recorded = robot_from_record(saved_robot, str(out / "config.json"))
        robot = robot_for_input(robot_ref, recorded, str(out)) if recorded else \
            train_robot(index, robot_ref)
        state = read_checkpoint(ckpt, cfg.runner.device)
        config_from(state["config"], ckpt)
        check_fits_robot(state, ckpt, robot)
        return robot, state
    if ckpt.is_file():
        raise ConfigError(f"{out} already holds a run (checkpoint.pt): --resume continues "
                          "it; give another -o for a new run")
    robot = train_robot(index, robot_ref)
    if init_from is None:
        return robot, None
    src_ckpt = checkpoint_of(init_from)
    state = read_checkpoint(src_ckpt, cfg.runner.device)
    check_fits_robot(state, src_ckpt, robot)
    return robot, state


def _resume_runner(runner: Runner, out: Path, state: dict[str, Any] | None) -> list[str]:
    """Load the run's checkpoint (and buffer, or refill it) and its metrics up to the
    checkpoint's iteration; the notes say what was not exact."""
    ckpt = out / "checkpoint.pt"
    notes = []
    if not load_checkpoint(runner, ckpt, state):
        steps = runner.refill_buffer() if runner.alg.amp else 0
        notes.append(f"no {ckpt.stem}.buffer.pt of iteration {runner.iteration} beside the "
                     f"checkpoint: the critic's policy-transition buffer was refilled by "
                     f"{steps} steps of the checkpoint's policy (no learning), so this "
                     "resume is not exact")
    if runner.resized_from is not None:
        notes.append(f"the checkpoint ran {runner.resized_from} environments, this resume "
                     f"{runner.env.n}: they start afresh from their resets (the learning "
                     "state carries over), so this resume is not exact")
    # rows after the checkpoint's iteration (a run killed after writing them) are redone
    history = read_metrics(out)
    runner.metrics = [m for m in history if m["iteration"] <= runner.iteration]
    return notes


def _write_new_run(out: Path, cfg: TrainConfig, robot: ResolvedRobot, index: Path,
                   record: dict[str, Any], lineage: dict[str, Any] | None,
                   init_from: Path | None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    inputs: dict[str, str | Path] = {"robot_model": Path(robot.model_path), "index": index}
    if init_from is not None:  # a warm start (its lineage below)
        inputs["init_from"] = checkpoint_of(init_from)
    write_json(out / "config.json", {
        "config": cfg.model_dump(mode="json"), "robot": record,
        "meta": make_meta(cfg.model_dump(mode="json"), inputs),
        **({"init_from": lineage} if lineage is not None else {})})


def _on_rank_devices(cfg: TrainConfig, comm: Comm) -> TrainConfig:
    """Data parallel on GPUs: each rank's networks and physics on its own GPU."""
    dev, env_dev = rank_device(cfg.runner.device, comm), rank_device(cfg.env.device, comm)
    if (dev, env_dev) == (cfg.runner.device, cfg.env.device):
        return cfg
    return cfg.model_copy(update={"runner": cfg.runner.model_copy(update={"device": dev}),
                                  "env": cfg.env.model_copy(update={"device": env_dev})})


def train_hours(metrics: list[dict[str, Any]]) -> float:
    """A run's training time [h]: its iterations' collect + update time (what model cards
    count in a lineage), without checkpoints, evaluation or start-up."""
    return sum(m.get("collect_s", 0.0) + m.get("update_s", 0.0) for m in metrics) / 3600.0


def _learn(runner: Runner, out: Path, record: dict[str, Any], iterations: int,
           on_iteration: Callable[[dict[str, Any]], None] | None,
           max_hours: float | None = None) -> tuple[bool, bool]:
    """Train for `iterations` with TensorBoard and checkpoints, or until the run's training
    time reaches `max_hours`; (Ctrl-C stopped it, the time budget stopped it). Data parallel:
    rank 0 writes the metrics, TensorBoard and the checkpoint, with every rank's own state
    gathered into it; the ranks stop together."""
    comm, lead = runner.comm, runner.comm.rank == 0
    spent = [train_hours(runner.metrics)]
    if comm.any(max_hours is not None and spent[0] >= max_hours):
        return False, True
    tb = TensorBoardLog(out) if lead else None

    def each(m: dict[str, Any]) -> None:
        spent[0] += train_hours([m])
        if tb is not None:
            tb.log(m)
        if on_iteration and lead:
            on_iteration(m)

    def over_budget() -> bool:
        return max_hours is not None and spent[0] >= max_hours

    def checkpoint(r: Runner) -> None:  # metrics first: a kill leaves them ahead, never behind
        ranks = comm.gather(r.local_state()) if comm.distributed else None
        if ranks is not None and len({x["checksum"] for x in ranks}) > 1:
            sums = [x["checksum"] for x in ranks]
            raise RuntimeError(f"data-parallel ranks drifted apart at iteration {r.iteration} "
                               f"(network and normaliser checksums {sums})")
        if lead:
            write_metrics(r, out)
            save_checkpoint(r, out / "checkpoint.pt", record, ranks)
            assert tb is not None
            tb.flush()
        comm.barrier()

    stop = _StopOnInterrupt()
    try:
        with stop:
            runner.learn(iterations, each, checkpoint,
                         should_stop=lambda: stop.requested() or over_budget())
    finally:
        if tb is not None:
            tb.close()
    if lead:
        write_metrics(runner, out)
    return comm.any(stop.requested()), comm.any(over_budget())


def run_train(out: Path, cfg: TrainConfig, robot_ref: ResolvedRobot | None,
              index: Path, iterations: int, resume: bool,
              on_iteration: Callable[[dict[str, Any]], None] | None = None,
              resume_overrides: dict[str, Any] | None = None,
              on_note: Callable[[str], None] | None = None,
              init_from: Path | None = None, max_hours: float | None = None) -> dict[str, Any]:
    if resume and init_from is not None:
        raise ConfigError("--init-from starts a new run; --resume continues one: give one")
    comm = from_env(cfg.runner.device)  # torchrun's group, or the one process
    lead = comm.rank == 0
    cfg = _on_rank_devices(cfg, comm)
    if resume:
        cfg = _resumed_config(out, resume_overrides, lead)
    if lead:  # rank 0 holds the run folder (and clears a killed run's temporary files)
        robot, state = _robot_and_state(out, cfg, robot_ref, index, resume, init_from)
    comm.barrier()
    if not lead:
        unlocked = _robot_and_state.__wrapped__  # type: ignore[attr-defined]  # functools.wraps
        robot, state = unlocked(out, cfg, robot_ref, index, resume, init_from)
    runner = build_runner(cfg, robot, index, comm)
    record = robot_record(load_model(robot))
    notes: list[str] = []
    lineage = None
    if init_from is not None:
        assert state is not None
        lineage = warm_start(runner, checkpoint_of(init_from), state)
        notes.append(lineage["note"])
    if resume:
        notes += _resume_runner(runner, out, state)
        if on_note:
            for n in notes:
                on_note(n)
    elif lead:
        _write_new_run(out, cfg, robot, index, record, lineage, init_from)
    t0, samples0, n_before = time.perf_counter(), runner.samples, len(runner.metrics)
    interrupted, budget = _learn(runner, out, record, iterations, on_iteration, max_hours)
    if interrupted:
        notes.append(f"interrupted: stopped after iteration {runner.iteration}, which the "
                     "checkpoint holds (--resume continues from it)")
    elif budget:
        notes.append(f"time budget: stopped after iteration {runner.iteration} at "
                     f"{train_hours(runner.metrics):.4f} h of collect + update (--max-hours "
                     f"{max_hours:g}), which the checkpoint holds")
    wall = time.perf_counter() - t0
    final = {k: v for k, v in runner.metrics[-1].items()} if runner.metrics else {}
    now = [m for m in runner.metrics[n_before:] if "collect_s" in m]
    learn_s = sum(m["collect_s"] + m["update_s"] for m in now)
    return {"iterations": runner.iteration, "samples": runner.samples,
            "samples_per_s": (runner.samples - samples0) / wall,  # run now (interrupts stop early)
            # what the progress bar shows: collecting and updating only (no checkpoint writes,
            # metrics, buffer refills or the first iteration's warm-up)
            "samples_per_s_learning": (runner.samples - samples0) / learn_s if learn_s > 0
            else float("nan"),
            "wall_s": wall, "final": final, "checkpoint": str(out / "checkpoint.pt"),
            "run": str(out), "robot": robot.spec.name, "notes": notes,
            "interrupted": interrupted, "time_budget_reached": budget,
            "train_hours": train_hours(runner.metrics)}


def warm_start(runner: Runner, src: Path, state: dict[str, Any], refill: bool = True
               ) -> dict[str, Any]:
    """Take over a checkpoint's networks (hmimic.rl.warm_start), remapping the actor where the
    action mapping changed, and refill the critic's policy buffer (its steps also move the
    observation normaliser, as any rollout does); returns the lineage."""
    from hmimic.rl import warm_start as W

    old_cfg = config_from(state["config"], src)
    same_loss = old_cfg.critic.loss == runner.cfg.critic.loss
    # a critic conditioned on other labels (or none) reads another input: it cannot be taken
    same_input = old_cfg.critic.condition == runner.cfg.critic.condition and \
        state["critic"]["norm.mean"].shape[-1] == runner.alg.dim_x
    keep_critic = same_loss and same_input and runner.cfg.critic.warm_start
    state, added = _widened(state, old_cfg, runner, src)
    try:
        taken = W.take_over(runner.alg, state, critic=keep_critic)
    except ValueError as e:
        raise ConfigError(f"--init-from {src}: {e}; warm starts keep the network sizes") from None
    old_off = np.asarray(state.get("action_offset_q", runner.stand_q), dtype=float)
    old_scale = saved_scale_q(state, old_cfg.policy.action_scale, len(runner.action_scale_q))
    remapped = W.mapping_changed(old_scale, old_off, runner.action_scale_q,
                                 runner.action_offset_q)
    if remapped:
        W.remap_actions(runner.alg.ac, old_scale, old_off, runner.action_scale_q,
                        runner.action_offset_q)
    std_note = f"; observation widened by {added} entries (zero weights)" if added else ""
    if runner.cfg.policy.warm_start_std is not None:
        W.raise_std(runner.alg.ac, runner.cfg.policy.warm_start_std)
        std_note += f"; action std raised to at least {runner.cfg.policy.warm_start_std:g}"
    steps = runner.refill_buffer() if runner.alg.amp and refill else 0
    critic_note = "" if keep_critic else \
        f"; motion critic fresh ({_fresh_critic_why(old_cfg, same_loss, same_input)})"
    return {"checkpoint": str(src), "iteration": int(state["iteration"]),
            "samples": int(state.get("samples", 0)), "taken": taken,
            "actions_remapped": remapped, "critic_taken": keep_critic,
            "note": f"warm start from {src} (iteration {state['iteration']}, "
                    f"{int(state.get('samples', 0)):,} samples): networks and normalisers "
                    f"taken over{', actor remapped to the new action mapping' if remapped else ''}"
                    f"{critic_note}{std_note}"
                    f"; optimisers, counters and envs fresh; critic buffer refilled by {steps} "
                    "steps of that policy"}


def _widened(state: dict[str, Any], old_cfg: TrainConfig, runner: Runner, src: Path
             ) -> tuple[dict[str, Any], int]:
    """The checkpoint's networks widened to the new observation where the new one only
    appends terms to the old one's (a gait clock added); another change is refused."""
    from hmimic.rl import warm_start as W
    from hmimic.sim.obs_terms import observation_names

    old = observation_names(old_cfg.env.observations, old_cfg.env.gait.nominal_period_s)
    new = tuple(runner.env.obs_spec.names)
    if new == old:
        return state, 0
    if new[:len(old)] != old:
        raise ConfigError(f"--init-from {src}: the observation's terms {list(old)} become "
                          f"{list(new)}; a warm start may only append terms to them")
    return W.widen_observation(state, runner.env.obs_spec.size)


def _fresh_critic_why(old_cfg: TrainConfig, same_loss: bool, same_input: bool) -> str:
    if not same_loss:
        return f"its output means another thing under {old_cfg.critic.loss}"
    if not same_input:
        return f"it read another input (critic_condition={old_cfg.critic.condition})"
    return "warm_start_critic=false"


class _StopOnInterrupt:
    """The first Ctrl-C asks the loop to stop after the current iteration and its checkpoint;
    a second one interrupts at once (the last checkpoint stays)."""

    def __init__(self) -> None:
        self._asked = False
        self._old: Any = None

    def requested(self) -> bool:
        return self._asked

    def _handler(self, signum: int, frame: Any) -> None:
        if self._asked:
            raise KeyboardInterrupt
        self._asked = True

    def __enter__(self) -> _StopOnInterrupt:
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc: object) -> None:
        import signal

        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
