"""The training loop: rollouts in the vectorised env, style rewards from the motion critic,
PPO and critic updates, metrics, checkpoints (atomic) and exact resume."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

from hmimic.io.artifacts import atomic_path
from hmimic.rl.config import TrainConfig
from hmimic.rl.critic import (
    CriticParams,
    MotionCritic,
    TransitionBuffer,
    critic_loss,
    style_reward,
)
from hmimic.rl.networks import ActorCritic, Normalizer, widen_first_layer
from hmimic.rl.ppo import PpoParams, ppo_loss, ppo_update
from hmimic.rl.storage import RolloutStorage
from hmimic.sim.env import VecEnv
from hmimic.sim.reference import ReferenceMotions
from hmimic.sim.spaces import POLICY_OBS_DIM, STYLE_DIM


class Runner:
    def __init__(self, env: VecEnv, reference: ReferenceMotions, cfg: TrainConfig,
                 stand_q: np.ndarray):
        torch.manual_seed(cfg.seed)
        torch.set_num_threads(cfg.torch_threads)
        self.env, self.ref, self.cfg = env, reference, cfg
        self.device = torch.device(cfg.device)
        self.stand_q = stand_q
        n, act = env.n, env.nu
        extra = STYLE_DIM if cfg.privileged_critic else 0
        self.ac = ActorCritic(POLICY_OBS_DIM, act, cfg.actor_hidden, cfg.critic_hidden,
                              cfg.init_std, extra).to(self.device)
        self.obs_norm = Normalizer(POLICY_OBS_DIM).to(self.device)
        self.priv_norm = Normalizer(STYLE_DIM).to(self.device)  # privileged critic inputs
        self.dim_x = STYLE_DIM * (cfg.style_history + 1)
        self.critic = MotionCritic(self.dim_x, cfg.motion_critic_hidden).to(self.device)
        # foreach: one kernel per step for all tensors (the per-tensor loop dominates on CPU)
        self.opt = torch.optim.Adam(self.ac.parameters(), lr=cfg.learning_rate, foreach=True)
        self.critic_opt = torch.optim.Adam(self.critic.net.parameters(), lr=cfg.critic_lr,
                                           foreach=True)
        self.storage = RolloutStorage(cfg.steps_per_env, n, POLICY_OBS_DIM, act, self.device,
                                      POLICY_OBS_DIM + extra if extra else 0)
        self.buffer = TransitionBuffer(cfg.buffer_size, self.dim_x, self.device)
        self.gen = torch.Generator().manual_seed(cfg.seed)
        self.np_rng = np.random.default_rng(cfg.seed)
        self.ppo = PpoParams(clip=cfg.clip, entropy_coef=cfg.entropy_coef, epochs=cfg.epochs,
                             minibatches=cfg.minibatches, desired_kl=cfg.desired_kl,
                             lr_min=cfg.lr_min)
        self.ppo_loss = torch.compile(ppo_loss) if cfg.compile else ppo_loss
        self.cp = CriticParams(loss=cfg.loss, eta=cfg.eta, gp_weight=cfg.gp_weight,
                               max_logit=cfg.style_max_logit)
        self.iteration, self.samples = 0, 0
        self.metrics: list[dict[str, Any]] = []
        self.obs = env.reset()
        self.priv = env.style()  # style features of the current state (privileged critic)
        self.hist = np.repeat(self.priv[:, None], cfg.style_history + 1, axis=1)
        self.ep_len = np.zeros(n)

    # ------------------------------------------------------------------ rollout
    def _t(self, x: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(x, dtype=torch.float32, device=self.device)

    def _critic_input(self, o: torch.Tensor, update: bool) -> torch.Tensor:
        """The value function's input: normalised observation [+ normalised privileged]."""
        if not self.cfg.privileged_critic:
            return o
        p = self._t(self.priv)
        if update:
            self.priv_norm.update(p)
        return torch.cat([o, self.priv_norm(p)], dim=-1)

    def _collect(self) -> dict[str, float]:
        cfg, env = self.cfg, self.env
        acc: dict[str, float] = {}
        lens: list[float] = []
        vel_err: list[float] = []
        styles: list[torch.Tensor] = []
        for _ in range(cfg.steps_per_env):
            obs_t = self._t(self.obs)
            self.obs_norm.update(obs_t)
            o = self.obs_norm(obs_t)
            c = self._critic_input(o, update=True)
            with torch.no_grad():
                mean = self.ac.actor(o)
                noise = torch.randn(mean.shape, generator=self.gen).to(self.device)
                a = mean + self.ac.log_std.exp() * noise  # own generator: no global RNG state
                logp, value = self.ac.log_prob(mean, a), self.ac.value(c)
            target = self.stand_q + cfg.action_scale * a.cpu().numpy().astype(np.float64)
            cmd = env.command.copy()
            res = env.step(target)
            self.hist = np.concatenate([self.hist[:, 1:], res.style[:, None]], axis=1)
            x = self._t(self.hist.reshape(env.n, -1))
            with torch.no_grad():
                r_style = style_reward(self.critic(x), self.cp)
            r = cfg.mu_vel * self._t(res.reward) + cfg.mu_style * r_style
            r = r + cfg.gamma * value * self._t(res.timeout.astype(np.float64))
            self.storage.add(o, a, logp, value, r, self._t(res.done.astype(np.float64)), c)
            self.buffer.add(x)
            for k, v in res.terms.items():
                acc[k] = acc.get(k, 0.0) + float(v.mean()) / cfg.steps_per_env
            styles.append(r_style)
            vel_err.append(float(np.abs(cmd[:, 0] - env.qvel[:, 0]).mean()))
            self.ep_len += 1
            lens += list(self.ep_len[res.done])
            self.ep_len[res.done] = 0
            self.priv = res.style.copy()
            if res.done.any():  # restart the history of reset environments
                s = env.style()[res.done]
                self.hist[res.done] = s[:, None]
                self.priv[res.done] = s
            self.obs = res.obs
        with torch.no_grad():
            last = self.ac.value(self._critic_input(self.obs_norm(self._t(self.obs)), False))
        self.storage.finish(last, cfg.gamma, cfg.lam)
        r_s = torch.stack(styles)
        acc["style_reward"], acc["style_reward_std"] = float(r_s.mean()), float(r_s.std())
        acc["style_reward_max"] = float(r_s.max())
        acc["episode_length"] = float(np.mean(lens)) if lens else float(self.ep_len.mean())
        acc["vel_x_abs_err"] = float(np.mean(vel_err))
        return {f"reward/{k}" if k not in ("episode_length", "vel_x_abs_err") else k: v
                for k, v in acc.items()}

    def _update_critic(self) -> dict[str, float]:
        cfg = self.cfg
        out: dict[str, float] = {}
        for _ in range(cfg.critic_updates):
            ref = self._t(self.ref.sample_transitions(self.np_rng, cfg.critic_batch,
                                                      cfg.style_history))
            gen = self.buffer.sample(cfg.critic_batch, self.gen)
            self.critic.norm.update(torch.cat([ref, gen]))
            loss, stats = critic_loss(self.critic, ref, gen, self.cp, self.gen)
            if not torch.isfinite(loss):
                raise FloatingPointError("critic loss is not finite")
            self.critic_opt.zero_grad()
            loss.backward()
            self.critic_opt.step()
            out = stats
        return {f"critic/{k}": v for k, v in out.items()}

    def train_iteration(self) -> dict[str, Any]:
        t0 = time.perf_counter()
        torch.set_num_threads(self.cfg.inference_threads)  # small batches: threads only contend
        try:
            roll = self._collect()
        finally:
            torch.set_num_threads(self.cfg.torch_threads)
        t1 = time.perf_counter()
        ppo = ppo_update(self.ac, self.opt, self.storage, self.ppo, self.gen, self.ppo_loss)
        if not all(np.isfinite(v) for v in ppo.values()):
            raise FloatingPointError("PPO loss is not finite")
        crit = self._update_critic()
        t2 = time.perf_counter()
        n = self.env.n * self.cfg.steps_per_env
        self.iteration += 1
        self.samples += n
        m = {"iteration": self.iteration, "samples": self.samples, **roll,
             **{f"ppo/{k}": v for k, v in ppo.items()}, **crit,
             "samples_per_s": n / (t2 - t0), "collect_s": t1 - t0, "update_s": t2 - t1,
             "unstable_resets": self.env.unstable_resets}
        self.metrics.append(m)
        return m

    def learn(self, iterations: int, checkpoint: Path | None = None,
              on_iteration: Callable[[dict[str, Any]], None] | None = None,
              max_rollbacks: int = 3) -> None:
        """Train `iterations` more; a non-finite loss reloads `checkpoint` (up to
        `max_rollbacks` times in a row before the error is raised)."""
        end = self.iteration + iterations
        rollbacks = 0  # in a row, from the same checkpoint
        while self.iteration < end:
            try:
                m = self.train_iteration()
            except FloatingPointError as e:
                if checkpoint is None or not checkpoint.is_file() or rollbacks >= max_rollbacks:
                    raise
                self.load(checkpoint)
                self.metrics.append({"iteration": self.iteration, "event": f"rollback: {e}"})
                rollbacks += 1
                self._reseed(rollbacks)  # an exact replay would meet the same NaN again
                continue
            if self.iteration % self.cfg.checkpoint_every == 0:
                rollbacks = 0
            if on_iteration:
                on_iteration(m)
            if checkpoint is not None and (self.iteration % self.cfg.checkpoint_every == 0
                                           or self.iteration == end):
                self.save(checkpoint)

    def _reseed(self, attempt: int) -> None:
        """New (still seed-determined) sampling streams for a retry after a rollback."""
        self.gen.manual_seed(self.cfg.seed * 1_000_003 + self.iteration * 101 + attempt)
        self.np_rng = np.random.default_rng([self.cfg.seed, self.iteration, attempt])

    # ------------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, Any]:
        return {"ac": self.ac.state_dict(), "obs_norm": self.obs_norm.state_dict(),
                "priv_norm": self.priv_norm.state_dict(), "priv": self.priv,
                "critic": self.critic.state_dict(), "opt": self.opt.state_dict(),
                "critic_opt": self.critic_opt.state_dict(), "iteration": self.iteration,
                "samples": self.samples, "gen": self.gen.get_state(),
                "torch_rng": torch.get_rng_state(),
                "np_rng": self.np_rng.bit_generator.state, "env": self.env.get_state(),
                "obs": self.obs, "hist": self.hist, "ep_len": self.ep_len,
                "config": self.cfg.model_dump(mode="json")}  # metrics live in metrics.parquet

    def _adopt_narrower_critic(self, s: dict[str, Any]) -> None:
        """A checkpoint whose value function saw only the observation, loaded into a privileged
        critic: its first layer gets zero columns for the new inputs (the same function), and
        Adam's moments for that weight get zero columns too."""
        key = "critic.0.weight"
        names = [n for n, _ in self.ac.named_parameters()]
        in_dim = int(self.ac.state_dict()[key].shape[1])
        if not widen_first_layer(s["ac"], key, in_dim):
            return
        moments = s["opt"]["state"].get(names.index(key), {})
        for m in ("exp_avg", "exp_avg_sq"):
            if m in moments:
                widen_first_layer(moments, m, in_dim)

    @staticmethod
    def buffer_path(path: Path) -> Path:
        return path.with_name(path.stem + ".buffer.pt")

    def save(self, path: Path) -> None:
        """The checkpoint (a few MB) and, beside it, the policy-transition buffer (large; an
        exact resume needs it, a resume without it refills it)."""
        with atomic_path(self.buffer_path(path)) as tmp:
            torch.save((self.buffer.data[:self.buffer.size].clone(), self.buffer.pos), tmp)
        with atomic_path(path) as tmp:
            torch.save(self.state_dict(), tmp)

    def load(self, path: Path) -> None:
        s = torch.load(path, map_location=self.device, weights_only=False)
        self._adopt_narrower_critic(s)
        self.ac.load_state_dict(s["ac"])
        self.obs_norm.load_state_dict(s["obs_norm"])
        if "priv_norm" in s:
            self.priv_norm.load_state_dict(s["priv_norm"])
        self.critic.load_state_dict(s["critic"])
        self.opt.load_state_dict(s["opt"])
        self.critic_opt.load_state_dict(s["critic_opt"])
        self.iteration, self.samples = s["iteration"], s["samples"]
        self.gen.set_state(s["gen"])
        torch.set_rng_state(s["torch_rng"])
        self.np_rng.bit_generator.state = s["np_rng"]
        self.env.set_full_state(s["env"])
        self.obs, self.hist, self.ep_len = s["obs"], s["hist"], s["ep_len"]
        self.priv = s["priv"] if "priv" in s else self.env.style()
        if "metrics" in s:  # checkpoints before 0.1.0+: the history was stored inside
            self.metrics = s["metrics"]
        else:  # a rollback forgets the iterations after the checkpoint
            self.metrics = [m for m in self.metrics if m["iteration"] <= self.iteration]
        bp = self.buffer_path(path)
        if bp.is_file():
            data, pos = torch.load(bp, map_location=self.device)
            self.buffer.size = data.shape[0]
            self.buffer.data[:self.buffer.size] = data
            self.buffer.pos = pos
