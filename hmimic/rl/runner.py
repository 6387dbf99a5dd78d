"""The training loop: rollouts in the vectorised env with the algorithm acting, style rewards
from its motion critic, the total reward composed from named terms (hmimic.sim.rewards.compose,
one weights table), updates, metrics and an in-memory rollback on a non-finite loss.

Checkpoint files are the stage layer's (hmimic.stages._checkpoint): the runner gives and takes
its whole state as a dict (`state_dict` / `load_state_dict`)."""

from __future__ import annotations

import copy
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from hmimic.rl.actions import saved_scale_q
from hmimic.rl.algorithm import AmpPpo
from hmimic.rl.config import TrainConfig
from hmimic.rl.distributed import Comm, rank_seed
from hmimic.rl.symmetry import MirrorMaps
from hmimic.sim.env import VecEnv
from hmimic.sim.reference import ReferenceMotions
from hmimic.sim.reward_terms import reward_weights
from hmimic.sim.rewards import compose

Metrics = dict[str, Any]


class Runner:
    def __init__(self, env: VecEnv, reference: ReferenceMotions, cfg: TrainConfig,
                 stand_q: np.ndarray, action_offset_q: np.ndarray | None = None,
                 action_scale_q: np.ndarray | None = None, mirror: MirrorMaps | None = None,
                 comm: Comm | None = None):
        torch.set_num_threads(cfg.runner.torch_threads)
        self.env, self.ref, self.cfg = env, reference, cfg
        self.stand_q = stand_q
        # target = offset + scale * a (hmimic.rl.actions); both travel with the checkpoint and
        # the export
        self.action_offset_q = stand_q if action_offset_q is None else action_offset_q
        self.action_scale_q = (np.full(env.nu, float(cfg.policy.action_scale))
                               if action_scale_q is None else action_scale_q)
        style_dim = env.style_spec.size
        groups = env.style_spec.slices()  # per-group separation in the critic metrics
        self.alg = AmpPpo(cfg, env.obs_spec.size, env.nu, env.n,
                          style_dim if cfg.policy.privileged_critic else 0, style_dim, reference,
                          groups, mirror, comm)
        self.comm = self.alg.comm
        self.weights = reward_weights(cfg.env.rewards, with_style=True)
        self.iteration, self.samples = 0, 0
        self.metrics: list[Metrics] = []
        self.obs = env.reset()
        self.priv = env.style()  # style features of the current state (privileged critic)
        self.hist = np.repeat(self.priv[:, None], cfg.critic.history + 1, axis=1)
        self.ep_len = np.zeros(env.n)
        self.resized_from: int | None = None  # a resume's saved env count, when another

    # ------------------------------------------------------------------ rollout
    def _step(self, acc: dict[str, float], lens: list[float],
              learn: bool = True) -> tuple[torch.Tensor, float]:
        """One policy step of every environment; `learn=False` only fills the critic's buffer
        (the PPO step is dropped)."""
        cfg, env, alg = self.cfg, self.env, self.alg
        a = alg.act(self.obs, self.priv if cfg.policy.privileged_critic else None)
        cmd, label = env.command.copy(), env.command_label.copy()  # what this step obeyed
        res = env.step(self.action_offset_q + self.action_scale_q * a)
        self.hist = np.concatenate([self.hist[:, 1:], res.style[:, None]], axis=1)
        r_style = alg.style_reward(self.hist.reshape(env.n, -1), label)
        terms = res.terms | {"style": r_style.cpu().numpy().astype(np.float64)}
        if learn:
            alg.process_step(compose(terms, self.weights), res.done, res.timeout, res.final_obs,
                             res.style if cfg.policy.privileged_critic else None)
        else:
            alg.discard_step()
        for k, v in res.terms.items():
            acc[k] = acc.get(k, 0.0) + float(v.mean()) / cfg.runner.steps_per_env
        for k, v in res.info.items():  # fell/<name>: the environments each condition ended
            if k.startswith("fell/"):
                acc[f"_term_{k[5:]}"] = acc.get(f"_term_{k[5:]}", 0.0) + v / env.n
        self.ep_len += 1
        lens += list(self.ep_len[res.done])
        self.ep_len[res.done] = 0
        self.priv = res.style.copy()
        if res.done.any():  # restart the history of reset environments
            s = env.style()[res.done]
            self.hist[res.done] = s[:, None]
            self.priv[res.done] = s
        self.obs = res.obs
        err = np.abs(cmd[:, 0] - env.qvel[:, 0])
        for li, name in enumerate(env.commands.labels or []):  # per commanded motion label
            sel = label == li
            if sel.any():
                acc[f"_err_{name}"] = acc.get(f"_err_{name}", 0.0) + float(err[sel].sum())
                acc[f"_n_{name}"] = acc.get(f"_n_{name}", 0.0) + float(sel.sum())
        return r_style, float(err.mean())

    def refill_buffer(self) -> int:
        """After a resume without the buffer file: run the current (stochastic) policy without
        learning until the critic's replay buffer is full again; returns the steps taken."""
        steps = 0
        while self.alg.buffer.size < self.alg.buffer.capacity:
            self._step({}, [], learn=False)
            steps += 1
        return steps

    def _collect(self) -> Metrics:
        acc: dict[str, float] = {}
        lens: list[float] = []
        steps = [self._step(acc, lens) for _ in range(self.cfg.runner.steps_per_env)]
        self.alg.finish_rollout(self.obs, self.priv if self.cfg.policy.privileged_critic else None)
        r_s = torch.stack([s for s, _ in steps])
        acc["style_reward"], acc["style_reward_std"] = float(r_s.mean()), float(r_s.std())
        acc["style_reward_max"] = float(r_s.max())
        out = {f"reward/{k}": v for k, v in acc.items() if not k.startswith("_")}
        for k in [k for k in acc if k.startswith("_err_")]:  # |v*_x - v_x| per command label
            name = k[len("_err_"):]
            out[f"vel_x_abs_err/{name}"] = acc[k] / acc[f"_n_{name}"]
        for k in [k for k in acc if k.startswith("_term_")]:  # share of envs a step
            out[f"termination/{k[len('_term_'):]}"] = acc[k] / self.cfg.runner.steps_per_env
        out["episode_length"] = float(np.mean(lens)) if lens else float(self.ep_len.mean())
        out["vel_x_abs_err"] = float(np.mean([e for _, e in steps]))
        return out

    def train_iteration(self) -> Metrics:
        t0 = time.perf_counter()
        # small batches: threads only contend
        torch.set_num_threads(self.cfg.runner.inference_threads)
        try:
            roll = self._collect()
        finally:
            torch.set_num_threads(self.cfg.runner.torch_threads)
        t1 = time.perf_counter()
        upd = self.alg.update()
        t2 = time.perf_counter()
        n = self.env.n * self.cfg.runner.steps_per_env * self.comm.world  # every rank's
        self.iteration += 1
        self.samples += n
        m = {"iteration": self.iteration, "samples": self.samples, **roll, **upd,
             "samples_per_s": n / (t2 - t0), "collect_s": t1 - t0, "update_s": t2 - t1,
             "unstable_resets": self.env.unstable_resets}
        if self.cfg.env.randomization.push_curriculum:  # the kick levels reached (mean, max)
            lv = self.env.pushes.level_m_s
            m |= {"push_level_m_s": float(lv.mean()), "push_level_max_m_s": float(lv.max())}
        self.metrics.append(m)
        return m

    def learn(self, iterations: int, on_iteration: Callable[[Metrics], None] | None = None,
              on_checkpoint: Callable[[Runner], None] | None = None,
              max_rollbacks: int = 3, should_stop: Callable[[], bool] | None = None) -> None:
        """Train `iterations` more. Every `checkpoint_every` iterations (and at the end) the
        state is snapshotted in memory and `on_checkpoint` is called (the stage writes the
        file); a non-finite loss restores the last snapshot with new sampling streams, up to
        `max_rollbacks` times in a row before the error is raised."""
        end = self.iteration + iterations
        snap = self.snapshot()
        rollbacks = 0  # in a row, from the same snapshot
        while self.iteration < end:
            try:
                m = self.train_iteration()
            except FloatingPointError as e:
                if rollbacks >= max_rollbacks:
                    raise
                self.restore(snap)
                self.metrics.append({"iteration": self.iteration, "event": f"rollback: {e}"})
                rollbacks += 1
                # new streams, each rank its own (rank 0: the seed, as in one process)
                self.alg.reseed(rank_seed(self.cfg.runner.seed, self.comm.rank),
                                self.iteration, rollbacks)
                continue
            if on_iteration:
                on_iteration(m)
            stop = self.comm.any(should_stop is not None and should_stop())  # together
            every = self.cfg.runner.checkpoint_every
            if self.iteration % every == 0 or self.iteration == end or stop:
                rollbacks = 0
                snap = self.snapshot()
                if on_checkpoint:
                    on_checkpoint(self)
            if stop:  # asked to stop (Ctrl-C): after a whole iteration and its checkpoint
                return

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict[str, Any]:
        """The whole training state (the checkpoint format; metrics live in metrics.parquet)."""
        return self.alg.state_dict() | {
            "priv": self.priv, "iteration": self.iteration, "samples": self.samples,
            "env": self.env.get_state(), "obs": self.obs, "hist": self.hist,
            "ep_len": self.ep_len, "config": self.cfg.model_dump(mode="json"),
            "action_offset_q": self.action_offset_q, "action_scale_q": self.action_scale_q}

    def load_state_dict(self, s: dict[str, Any]) -> None:
        """The checkpoint's whole state; where it holds another number of environments (a
        resume with a new env.num_envs) the environments start afresh from their resets and
        the return scaler keeps its statistics, not the per-environment returns: the
        learning state carries over, the resume is not exact (`resized_from` says so)."""
        n_saved = int(np.asarray(s["ep_len"]).shape[0])
        self.resized_from = n_saved if n_saved != self.env.n else None
        self.alg.load_state_dict(s)
        self.iteration, self.samples = s["iteration"], s["samples"]
        if self.resized_from is None:
            self.env.set_full_state(s["env"])
            self.obs, self.hist, self.ep_len = s["obs"], s["hist"], s["ep_len"]
            self.priv = s["priv"] if "priv" in s else self.env.style()
        self.action_offset_q = s.get("action_offset_q", self.stand_q)
        self.action_scale_q = saved_scale_q(s, self.cfg.policy.action_scale, self.env.nu)
        if self.alg.mirror is not None:  # the action map follows the checkpoint's mapping
            self.alg.mirror = self.alg.mirror.with_actions(self.action_offset_q,
                                                           self.action_scale_q)
        self.metrics = [m for m in self.metrics if m["iteration"] <= self.iteration]

    def local_state(self) -> dict[str, Any]:
        """What this rank owns (data parallel): its environments, their observations and
        histories, its sampling streams, return scaler and replay buffer; the rest of the
        state is the same on every rank."""
        a = self.alg.state_dict()
        data, pos = self.alg.buffer_state()
        return {"env": self.env.get_state(), "obs": self.obs, "hist": self.hist,
                "ep_len": self.ep_len, "priv": self.priv, "gen": a["gen"],
                "np_rng": a["np_rng"], "return_scaler": a.get("return_scaler"),
                "buffer": {"data": data, "pos": pos}, "checksum": self.alg.checksum()}

    def load_local_state(self, s: dict[str, Any]) -> None:
        self.env.set_full_state(s["env"])
        self.obs, self.hist, self.ep_len, self.priv = s["obs"], s["hist"], s["ep_len"], s["priv"]
        self.alg.gen.set_state(s["gen"])
        self.alg.np_rng.bit_generator.state = s["np_rng"]
        if self.alg.returns is not None and s["return_scaler"] is not None:
            self.alg.returns.load(s["return_scaler"])
        self.alg.load_buffer_state(s["buffer"]["data"], s["buffer"]["pos"])

    def snapshot(self) -> dict[str, Any]:
        return {"alg": self.alg.snapshot(), "runner": {
            "iteration": self.iteration, "samples": self.samples,
            "env": self.env.get_state(),  # already a copy
            **copy.deepcopy({"priv": self.priv, "obs": self.obs, "hist": self.hist,
                             "ep_len": self.ep_len})}}

    def restore(self, snap: dict[str, Any]) -> None:
        self.alg.restore(snap["alg"])
        r = copy.deepcopy(snap["runner"])
        self.iteration, self.samples = r["iteration"], r["samples"]
        self.env.set_full_state(r["env"])
        self.obs, self.hist, self.ep_len, self.priv = r["obs"], r["hist"], r["ep_len"], r["priv"]
        self.metrics = [m for m in self.metrics if m["iteration"] <= self.iteration]
