"""Stage `evaluate`: the paper's experiments on a trained run, written as a report folder.

Protocols (hmimic.eval.protocols) get the policy and envs built here; this stage writes their
tables (Parquet), figures (PNG), optional videos (MP4) and one report.md linking everything.
Every env here starts from the stand pose, with pushes off unless the protocol scripts them and
episodes long enough that only falls end them. Environment 0 of each batch has the nominal
physics; the others draw theirs from the training randomisation ranges.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch

from hmimic.errors import ConfigError, HmimicError
from hmimic.eval import protocols as P
from hmimic.eval.config import EvaluateConfig
from hmimic.eval.gait import ContactRule
from hmimic.eval.wasserstein import distance_table
from hmimic.io.artifacts import make_meta, write_json
from hmimic.robot.spec import ResolvedRobot
from hmimic.sim.env import VecEnv
from hmimic.sim.terrain import stairs_layout
from hmimic.stages._checkpoint import run_config
from hmimic.stages._files import (
    EXPORT_FILES,
    json_records,
    locked_output,
    previous_outputs,
    remove_stale,
)
from hmimic.stages._files import save_fig as _save_fig
from hmimic.stages._files import save_table as _save_table
from hmimic.stages._index import read_index
from hmimic.stages._policy import evaluation_env, load_policy, write_policy_files
from hmimic.stages._report import write_report
from hmimic.stages._sim import index_robot, load_reference, load_sim, write_video
from hmimic.stages._transitions import (
    run_sim2sim_sweep,
    run_transitions,
    summarize_transitions,
)

DEFAULT_INDEX = Path("data/processed/retarget/index.json")
PUSH_MAGNITUDES = np.round(np.arange(0.2, 1.01, 0.1), 2)
STAIR_HEIGHTS_M = (0.025, 0.05, 0.075, 0.1)


class Context:
    """The policy, its config and an env factory shared by the protocols."""

    def __init__(self, run: Path, robot: ResolvedRobot | None, seed: int):
        # One intra-op thread: the policy's batches of a few envs gain nothing from more, and
        # more contend with the simulation (an evaluation beside two training runs on 2 cores
        # took over 30 min instead of 2.6; its gait table came out identical with 1 and 2).
        torch.set_num_threads(1)
        self.run, self.seed = run, seed
        self.tp = load_policy(run, robot)
        self.pol, self.cfg, self.robot = self.tp.policy, self.tp.cfg, self.tp.robot
        self.model, self.xml = self.tp.model, self.tp.xml
        self.names = list(self.robot.actuated_joints)

    @property
    def knees(self) -> tuple[int, int] | None:
        """The knee joints' indices (the spec's l_knee / r_knee roles), where it names both."""
        roles = self.robot.config.roles
        l, r = roles.get("l_knee"), roles.get("r_knee")
        return (self.names.index(l), self.names.index(r)) if l in self.names and \
            r in self.names else None

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.tp.act(obs)

    @functools.cached_property
    def support(self) -> tuple[np.ndarray, np.ndarray]:
        """The stand pose's CoM (3,) and sole footprint points (K, 2), once per context."""
        from hmimic.sim.model import stand_qpos, stand_support

        return stand_support(self.model, stand_qpos(self.model, self.robot.stand_q()))

    @functools.cached_property
    def no_step(self) -> dict[str, Any]:
        """The stand pose's no-step push bound (`no_step_bound`), once for push and stand."""
        return no_step_bound(self)

    def env(self, n: int, model: Any = None) -> VecEnv:
        return evaluation_env(self.tp, n, self.seed, model)


def run_sweep(ctx: Context, out: Path, envs: int, v_max: float | None, video: bool
              ) -> dict[str, Any]:
    from hmimic.viz.eval_plots import sweep_figure

    top = v_max if v_max is not None else ctx.cfg.env.commands.lin_vel_x[1]
    res = P.velocity_sweep(ctx.env(envs), ctx.act, top, joint_names=ctx.names)
    res["files"] = [_save_table(res["table"], out / "sweep.parquet"),
                    _save_table(res["series"], out / "sweep_series.parquet"),
                    _save_fig(sweep_figure(res["series"], res["table"],
                                           f"{ctx.run.name}: velocity sweep 0-{top:g} m/s"),
                              out / "sweep.png")]
    if video:
        res["files"].append(_video(ctx, res["recording"], out / f"sweep_0-{top:g}mps.mp4"))
    res["v_max"] = top
    return res


def run_gait(ctx: Context, out: Path, index: Path, reps: int, seed: int, video: bool = False,
             heading_hold_gain: float | None = None) -> dict[str, Any]:
    from hmimic.eval.rollout import heading_hold
    from hmimic.viz.eval_plots import gait_bars

    ref = load_reference(index)
    # the forward gaits only: a stand has no speed to match, a sidestep moves across its heading
    clips = [c for c in ref.clips if c.label not in ("stand", "sidestep")]
    hooks = (heading_hold(heading_hold_gain),) if heading_hold_gain else ()
    res = P.gait_vs_reference(ctx.env, ctx.act, clips, reps, ctx.names, hooks=hooks,
                              knees=ctx.knees)
    res["heading_hold_gain"] = heading_hold_gain
    labels = {c.name: c.label for c in clips}
    w1 = pd.DataFrame(distance_table(res["policy_features"], res["reference_features"], labels,
                                     len(ctx.names), seed=seed))
    keys = ["step_freq_hz", "stride_m", "clearance_m", "slip_m_s", "duty", "amplitude_rad_LARM"]
    res["w1"] = w1
    res["files"] = [_save_table(res["table"], out / "gait.parquet"),
                    _save_table(w1, out / "w1.parquet"),
                    _save_table(res["joint_gaps"], out / "joint_gaps.parquet"),
                    _save_fig(gait_bars(res["table"], keys, f"{ctx.run.name}: gait vs reference"),
                              out / "gait.png")]
    if video:
        res["files"] += _gait_frames(ctx, res, clips, out)
    return res


def _gait_frames(ctx: Context, res: dict[str, Any], clips: list[Any], out: Path) -> list[str]:
    """Per walk or run clip: rendered frames of the policy at the clip's speed above the clip's
    own (`gait_frames_CLIP.png`); clips whose policy environment fell are skipped."""
    from hmimic.viz.gait_frames import gait_frames_figure

    rec, (start, stop), reps = res["recording"], res["window"], res["reps"]
    files = []
    for k, c in enumerate(clips):
        w = rec.env(k * reps, start, stop)
        if c.label not in ("walk", "run") or len(w["q"]) < stop - start:
            continue
        pol = np.concatenate([w["base_pos_m"], w["base_quat_wxyz"], w["q"]], axis=1)
        ref = np.concatenate([c.root_pos_m, c.root_quat_wxyz, c.q], axis=1)
        speed = float(w["command"][:, 0].mean())
        rows = [(f"policy, {speed:.2f} m/s", pol, w["sole_pos_world_m"], rec.dt_s),
                (f"reference\n{c.name}", ref, c.feet_pos_world_m, 1.0 / c.fps)]
        try:
            fig = gait_frames_figure(ctx.model, rows, ContactRule())
        except Exception as e:  # noqa: BLE001 (no GL context)
            raise HmimicError(f"rendering unavailable ({e}); set MUJOCO_GL=egl") from None
        files.append(_save_fig(fig, out / f"gait_frames_{c.name}.png"))
    return files


def run_turn(ctx: Context, out: Path, v_max: float | None, reps: int = 2) -> dict[str, Any]:
    """Yaw-rate tracking standing and at 0.8 of the top speed, over the trained yaw range."""
    from hmimic.viz.eval_plots import turn_figure

    c = ctx.cfg.env.commands
    top = v_max if v_max is not None else min(c.lin_vel_x[1], c.max_lin_vel_x, 1.0)
    speeds = np.array([0.0, round(0.8 * top, 2)])
    yaw = np.unique(np.round(np.linspace(c.yaw_rate[0], c.yaw_rate[1], 5), 4))
    res = P.turn_tracking(ctx.env(len(speeds) * len(yaw) * reps), ctx.act, speeds, yaw, reps)
    res["files"] = [_save_table(res["table"], out / "turn.parquet"),
                    _save_fig(turn_figure(res["table"], f"{ctx.run.name}: yaw-rate tracking"),
                              out / "turn.png")]
    return res


def no_step_bound(ctx: Context) -> dict[str, Any]:
    """The LIP bound on pushes taken standing without a step (hmimic.eval.capture), in the
    stand pose (facing +x): per push-matrix direction, and the share of standard pushes."""
    from hmimic.eval.capture import fraction_within, no_step_push_bound

    com, pts = ctx.support
    ang = np.arange(len(P.DIRECTIONS)) * np.pi / 4
    bound = no_step_push_bound(com, pts, ang)
    return {"com_height_m": float(com[2]),
            "bound_m_s": dict(zip(P.DIRECTIONS, bound.round(3).tolist(), strict=True)),
            "standard_push_share": fraction_within(
                com, pts, P.STANDARD_PUSHES["push_velocity_m_s"])}


def push_falls_by_bound(ctx: Context, pushes: pd.DataFrame) -> dict[str, Any]:
    """The stand protocol's kicks against the stand pose's no-step bound along their
    direction (adds the `no_step_bound_m_s` column; falls_by_bound)."""
    from hmimic.eval.capture import falls_by_bound, no_step_push_bound

    com, pts = ctx.support
    pushes["no_step_bound_m_s"] = no_step_push_bound(com, pts, pushes["direction_rad"].to_numpy())
    return falls_by_bound((pushes["dv_m_s"] / pushes["no_step_bound_m_s"]).to_numpy(),
                          pushes["fell_after"].to_numpy(),
                          stepped_after=(pushes["steps_after"] > 0).to_numpy())


def run_push(ctx: Context, out: Path, reps: int, video: bool,
             speeds: tuple[float, ...] = (0.5,)) -> dict[str, Any]:
    from hmimic.viz.eval_plots import push_heatmap

    n = len(P.DIRECTIONS) * len(PUSH_MAGNITUDES) * reps
    tables, files = {}, []
    for v in (0.0, *speeds):
        name = "stand" if v == 0.0 else f"walk_{v:g}"
        # beyond a walk the command ramps up at 0.5 m/s^2 and the kick comes 3 s after it peaks
        ramped = v > 1.0
        t = P.push_matrix(ctx.env(n), ctx.act, PUSH_MAGNITUDES, reps, v,
                          push_at_s=v / 0.5 + 3.0 if ramped else 3.0,
                          accel_m_s2=0.5 if ramped else None)
        tables[name] = t
        files += [_save_table(t, out / f"push_{name}.parquet"),
                  _save_fig(push_heatmap(t, f"{ctx.run.name}: survival after a push, {name}"),
                            out / f"push_{name}.png")]
    if video:
        files.append(_push_video(ctx, out))
    return {"tables": tables, "files": files, "reps": reps, "no_step": ctx.no_step}


def run_stand(ctx: Context, out: Path, episodes: int, video: bool) -> dict[str, Any]:
    """Stand 20 s under the standard random pushes (P.STANDARD_PUSHES); environment 0 has the
    nominal physics, the others the training ranges'."""
    res = P.stand_under_pushes(evaluation_env(ctx.tp, episodes, ctx.seed,
                                              randomization=P.STANDARD_PUSHES), ctx.act)
    res["no_step"] = ctx.no_step
    res["by_bound"] = push_falls_by_bound(ctx, res["push_table"])
    res["files"] = [_save_table(res["table"], out / "stand.parquet"),
                    _save_table(res["push_table"], out / "stand_pushes.parquet")]
    if video:
        res["files"].append(_video(ctx, res["recording"], out / "stand_pushes_20s.mp4"))
    return res


def run_stairs(ctx: Context, out: Path, envs: int, command: float = 0.5) -> dict[str, Any]:
    rows = []
    for h in STAIR_HEIGHTS_M:
        _, model, _ = load_sim(ctx.tp.resolved, ctx.cfg.env.sim, terrain="stairs",
                               stair_height_m=h)
        lay = stairs_layout(step_height_m=h)
        seconds = lay["end_x_m"] / command + 6.0
        rows.append({"step_height_mm": h * 1000} | P.stairs_trial(ctx.env(envs, model), ctx.act,
                                                                  lay, command, seconds))
    table = pd.DataFrame(rows)
    return {"table": table, "files": [_save_table(table, out / "stairs.parquet")]}


def run_sim2sim(ctx: Context, out: Path, seconds: float = 10.0) -> dict[str, Any]:
    from hmimic.deploy import runner as D

    exp = out / "export"
    write_policy_files(ctx.tp, exp / "policy")
    layout = D.load_layout(str(exp / "policy.json"))
    pol = D.OnnxPolicy(str(exp / "policy.onnx"))
    commands = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.0]])
    rows = []
    for s in D.standard_setups():
        r = D.run_episodes(pol, ctx.xml, layout, s, commands, seconds, ctx.seed)
        rows.append({"setup": s.name, "survival": r["survival"],
                     "tracking_error_m_s": r["tracking_error_m_s"],
                     "speed_at_0_0.5_1.0_m_s": " / ".join(f"{v:.2f}" for v in r["speed_x_m_s"]),
                     "timestep_ms": r["timestep_s"] * 1000, "substeps": r["substeps"]})
    table = pd.DataFrame(rows)
    return {"table": table, "randomization": ctx.cfg.env.randomization.model_dump(mode="json"),
            "fall_height_m": float(layout.get("termination", {}).get("min_base_height_m", 0.5)),
            "files": [_save_table(table, out / "sim2sim.parquet"), *EXPORT_FILES]}


def _video(ctx: Context, rec: Any, path: Path, env_i: int = 0) -> str:
    from hmimic.eval.gait import heading_speed
    from hmimic.viz.video import render_frames

    w = rec.env(env_i)
    qpos = np.concatenate([w["base_pos_m"], w["base_quat_wxyz"], w["q"]], axis=1)
    along, _ = heading_speed(w["base_pos_m"], w["base_quat_wxyz"], rec.dt_s)
    try:
        frames = render_frames(ctx.model, qpos, w["command"][:, 0], along)
    except Exception as e:  # noqa: BLE001 (no GL context)
        raise HmimicError(f"rendering unavailable ({e}); set MUJOCO_GL=egl") from None
    write_video(path, frames, int(round(0.5 / rec.dt_s)))
    return path.name


def _push_video(ctx: Context, out: Path) -> str:
    """Standing, then a 0.5 m/s push every 3 s from forward, left, back, right."""
    dirs = [0.0, np.pi / 2, np.pi, -np.pi / 2]

    def kick(e: VecEnv, t: int) -> None:
        k, r = divmod(t, int(round(3.0 / e.dt)))
        if r == 0 and 1 <= k <= len(dirs):
            a = dirs[k - 1]
            e.kick(np.arange(e.n), np.array([[0.5 * np.cos(a), 0.5 * np.sin(a)]]))
    env = ctx.env(1)
    rec = P.record(env, ctx.act, P.constant((0.0, 0.0, 0.0), 1), int(15.0 / env.dt), (kick,))
    return _video(ctx, rec, out / "push_stand_0.5mps.mp4")


def _check_index_robot(index: Path, robot: ResolvedRobot) -> None:
    """The gait protocol's clips must be retargeted to the robot the policy drives."""
    made_for = index_robot(index)
    if made_for is not None and not made_for.same_robot(robot.spec):
        raise ConfigError(f"{index}: clips retargeted to robot {made_for.spec.name!r}, but the "
                          f"policy drives {robot.spec.name!r}; give --index of that robot's "
                          "clips (hmimic retarget --robot ...)")


def gait_index(run: Path, index: Path | None) -> Path:
    """The gait protocol's clips: `index` where given, else the dataset index the run trained
    on (its config.json's inputs) where that file is here, else the default JAXON index."""
    if index is not None:
        return index
    _, saved = run_config(run)
    trained = saved.get("meta", {}).get("inputs", {}).get("index", {}).get("path")
    return Path(trained) if trained and Path(trained).is_file() else DEFAULT_INDEX


@locked_output("out", "evaluate")
def run_evaluate(run: Path, robot: ResolvedRobot | None, index: Path | None,
                 out: Path, cfg: EvaluateConfig,
                 progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    protocols, seed, envs, v_max = list(cfg.protocols), cfg.seed, cfg.envs, cfg.v_max
    video, push_reps = cfg.video, cfg.push_reps
    if "gait" in protocols:
        index = gait_index(run, index)
        if not index.is_file():
            raise ConfigError(f"--index: {index} not found (run 'hmimic retarget' first)")
        read_index(index)  # a malformed index fails now, before the policy is loaded
    transitions_index = gait_index(run, index) if "transitions" in protocols else None
    ctx = Context(run, robot, seed)
    if "gait" in protocols and index is not None:
        _check_index_robot(index, ctx.tp.resolved)
    out.mkdir(parents=True, exist_ok=True)
    previous = previous_outputs(out)
    results: dict[str, Any] = {}
    timing: dict[str, float] = {}
    steps: dict[str, Callable[[], dict[str, Any]]] = {
        "sweep": lambda: run_sweep(ctx, out, envs, v_max, video),
        "gait": lambda: run_gait(ctx, out, index, max(2, envs // 4), seed,  # type: ignore
                                 video, cfg.heading_hold_gain),
        "turn": lambda: run_turn(ctx, out, v_max),
        "push": lambda: run_push(ctx, out, push_reps, video, cfg.push_speeds_m_s),
        "stand": lambda: run_stand(ctx, out, cfg.stand_episodes, video),
        "stairs": lambda: run_stairs(ctx, out, envs),
        "sim2sim": lambda: run_sim2sim(ctx, out),
        "transitions": lambda: run_transitions(ctx, out, envs, cfg.transition_episodes, v_max,
                                               transitions_index, video, _video),
        "sim2sim_sweep": lambda: run_sim2sim_sweep(ctx, out, v_max)}
    for p in protocols:
        if progress:
            progress(p)
        t0 = time.perf_counter()
        results[p] = steps[p]()
        timing[p] = time.perf_counter() - t0
    inputs: dict[str, str | Path] = {"checkpoint": ctx.tp.checkpoint,
                                     "robot_model": Path(ctx.tp.resolved.model_path)}
    if index is not None and "gait" in protocols:
        inputs["index"] = index
    config = cfg.model_dump(mode="json") | {
              "contact_rule": ContactRule().as_dict(),
              "push_magnitudes_m_s": PUSH_MAGNITUDES.tolist(),
              "stair_heights_m": list(STAIR_HEIGHTS_M)}
    written = sorted({f for r in results.values() for f in r.get("files", [])}
                     | {"summary.json", "report.md"})
    summary = summarize(results) | {"timing_s": timing,
                                    "meta": make_meta(config, inputs), "files": written,
                                    "schema": {"name": "hmimic.evaluation", "version": 1}}
    write_json(out / "summary.json", summary)
    write_report(out, ctx.run.name, results, summary, ctx.cfg)
    remove_stale(out, previous, set(written))
    return summary



def summarize(results: dict[str, Any]) -> dict[str, Any]:
    """JSON-safe tables of every protocol that ran."""
    s: dict[str, Any] = {}
    if "sweep" in results:
        s["sweep"] = {"table": json_records(results["sweep"]["table"]),
                      "transitions": results["sweep"]["transitions"],
                      "v_max": results["sweep"]["v_max"]}
    if "gait" in results:
        s["gait"] = {"table": json_records(results["gait"]["table"]),
                     "w1": json_records(results["gait"]["w1"]),
                     "joint_gaps": json_records(results["gait"]["joint_gaps"])}
    if "turn" in results:
        s["turn"] = {"table": json_records(results["turn"]["table"]), "fit": results["turn"]["fit"]}
    if "push" in results:
        s["push"] = {k: json_records(v) for k, v in results["push"]["tables"].items()}
        s["push_no_step_bound"] = results["push"]["no_step"]
    if "stand" in results:
        r = results["stand"]
        s["stand"] = {"survival": r["survival"], "survival_ci95": list(r["survival_ci95"]),
                      "episodes": r["episodes"],
                      "seconds": r["seconds"], "pushes": r["pushes"],
                      "no_step_bound": r["no_step"], "falls_by_bound": r["by_bound"],
                      "table": json_records(r["table"]),
                      "push_table": json_records(r["push_table"])}
    if "stairs" in results:
        s["stairs"] = json_records(results["stairs"]["table"])
    if "sim2sim" in results:
        s["sim2sim"] = {"table": json_records(results["sim2sim"]["table"]),
                        "training_randomization": results["sim2sim"]["randomization"]}
    if "transitions" in results:
        s["transitions"] = summarize_transitions(results["transitions"])
    if "sim2sim_sweep" in results:
        r = results["sim2sim_sweep"]
        s["sim2sim_sweep"] = {"table": json_records(r["table"]), "v_max": r["v_max"],
                              "survived_changed": r["survived_changed"], "changed": r["changed"]}
    return s
