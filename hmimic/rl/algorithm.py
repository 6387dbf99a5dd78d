"""The learning algorithm, after rsl_rl's split: PPO with an optional adversarial motion critic
(AMP / HumanMimic's Wasserstein critic), owning its networks, optimisers, rollout storage,
policy-transition buffer and random streams.

It works with any vectorised env that gives observations, rewards and dones:

    alg = AmpPpo(cfg, obs_dim, act_dim, num_envs)
    for each iteration:
        for each step:  a = alg.act(obs); obs, r, done, timeout = env.step(a)
                        alg.process_step(r, done, timeout)
        alg.finish_rollout(obs); metrics = alg.update()

With a motion critic (`style_dim > 0` and a reference sampler), the caller also scores each
step's style transitions with `alg.style_reward(x)` (which stores them for the critic) and
composes the total reward from its named terms before `process_step`. `update` runs PPO, then
the critic. `snapshot` / `restore` keep a copy of the whole learning state in memory.
"""

from __future__ import annotations

import copy
import math
import os
import warnings
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np
import torch

from hmimic.rl.config import TrainConfig
from hmimic.rl.critic import (
    MotionCritic,
    TransitionBuffer,
    critic_loss,
    group_separation,
    heldout_rates,
    style_reward,
)
from hmimic.rl.distributed import Comm, rank_seed
from hmimic.rl.networks import ActorCritic, Normalizer
from hmimic.rl.ppo import ppo_loss, ppo_update
from hmimic.rl.storage import RolloutStorage
from hmimic.rl.symmetry import MirrorMaps, symmetry_loss


class TransitionSource(Protocol):
    """Reference style transitions for the critic (hmimic.sim.reference.ReferenceMotions)."""

    labels: list[str]

    def sample_labelled_transitions(self, rng: np.random.Generator, n: int, steps: int
                                    ) -> tuple[np.ndarray, np.ndarray]:
        ...


def check_finite(comm: Comm, finite: bool, what: str) -> None:
    """Raise FloatingPointError on every rank when `what` is not finite on any (data parallel:
    a rank that raised alone would leave the others waiting in the next all-reduce; all of
    them roll back together). One process: this process's own check."""
    if comm.any(not finite):
        raise FloatingPointError(f"{what} is not finite" if not finite
                                 else f"{what} is not finite on another rank")


class ReturnScaler:
    """Rewards divided by the running std of each environment's discounted return (SB3's
    VecNormalize reward scaling): value targets of order one whatever the reward's scale."""

    def __init__(self, n: int, gamma: float, clip: float = 10.0, eps: float = 1e-8):
        self.gamma, self.clip, self.eps = gamma, clip, eps
        self.ret = np.zeros(n)
        self.mean, self.var, self.count = 0.0, 1.0, 1e-4

    def scale(self, r: np.ndarray, done: np.ndarray, comm: Comm | None = None) -> np.ndarray:
        """r / std of the discounted return; with a distributed `comm` the batch is every
        rank's environments."""
        self.ret = self.ret * self.gamma + r
        if comm is not None and comm.distributed:
            n, m, v = comm.moments(torch.as_tensor(self.ret, dtype=torch.float64)[:, None])
            b_mean, b_var, b = float(m[0]), float(v[0]), n
        else:
            b_mean, b_var, b = float(self.ret.mean()), float(self.ret.var()), len(self.ret)
        delta, total = b_mean - self.mean, self.count + b
        self.var = (self.var * self.count + b_var * b + delta**2 * self.count * b / total) / total
        self.mean, self.count = self.mean + delta * b / total, total
        self.ret[np.asarray(done, dtype=bool)] = 0.0
        return np.clip(r / np.sqrt(self.var + self.eps), -self.clip, self.clip)

    def state(self) -> dict[str, Any]:
        return {"ret": self.ret.copy(), "mean": self.mean, "var": self.var, "count": self.count}

    def load(self, s: dict[str, Any]) -> None:
        """The saved statistics; the per-environment returns too where the saved state ran
        as many environments (else they start at 0: a resume or warm start with another
        env.num_envs)."""
        self.mean, self.var, self.count = s["mean"], s["var"], s["count"]
        if s["ret"].shape == self.ret.shape:
            self.ret = s["ret"].copy()
        else:
            self.ret = np.zeros_like(self.ret)


def _can_compile() -> bool:
    """torch.compile on CPU builds C++ (inductor): without a compiler, warn and run eager."""
    import shutil

    cxx = os.environ.get("CXX", "c++")
    if shutil.which(cxx) or shutil.which("g++") or shutil.which("clang++"):
        return True
    warnings.warn("compile=true but no C++ compiler was found: the PPO loss runs uncompiled "
                  "(same results, about 20 % slower updates)", stacklevel=3)
    return False


class AmpPpo:
    def __init__(self, cfg: TrainConfig, obs_dim: int, act_dim: int, num_envs: int,
                 priv_dim: int = 0, style_dim: int = 0,
                 reference: TransitionSource | None = None,
                 style_groups: dict[str, slice] | None = None,
                 mirror: MirrorMaps | None = None, comm: Comm | None = None):
        self.cfg, self.device = cfg, torch.device(cfg.runner.device)
        # data parallel: every rank its own environments and sampling streams, the networks
        # and their updates the same on all (hmimic.rl.distributed)
        self.comm = comm or Comm()
        if cfg.ppo.symmetry_loss > 0 and mirror is None:
            raise ValueError("symmetry_loss > 0 needs the robot's mirror maps")
        self.mirror = mirror  # left-right maps of observations and actions (symmetry loss)
        self.priv_dim = priv_dim
        self.amp = style_dim > 0 and reference is not None
        self.reference = reference
        self.style_groups = style_groups or {}  # feature group -> slice of one frame
        self.d_ref_mean = 0.0  # running means of D on reference and on policy samples
        self.d_gen_mean = 0.0  # (centred r^S)
        self.d_gen_std = 1.0  # running std of D on policy samples (standardised r^S)
        # a label-conditioned critic sees [one-hot motion label, transition] (critic_condition)
        self.n_cond = len(reference.labels) if (self.amp and reference is not None and
                                                cfg.critic.condition == "label") else 0
        self.dim_x = style_dim * (cfg.critic.history + 1) + self.n_cond
        with torch.random.fork_rng(devices=[]):  # seeded init, global RNG left as it was
            torch.manual_seed(cfg.runner.seed)
            pol = cfg.policy
            self.ac = ActorCritic(obs_dim, act_dim, pol.actor_hidden, pol.critic_hidden,
                                  pol.init_std, priv_dim, pol.init).to(self.device)
            self.obs_norm = Normalizer(obs_dim).to(self.device)
            self.priv_norm = Normalizer(priv_dim or style_dim or 1).to(self.device)
            self.critic = MotionCritic(max(self.dim_x, 1), cfg.critic.hidden
                                       ).to(self.device)
        # foreach: one kernel per step for all tensors (the per-tensor loop dominates on CPU)
        self.opt = torch.optim.Adam(param_groups(self.ac, cfg.ppo.learning_rate,
                                                 cfg.ppo.value_learning_rate), foreach=True)
        self.critic_opt = torch.optim.Adam(self.critic.net.parameters(), lr=cfg.critic.lr,
                                           foreach=True)
        self.storage = RolloutStorage(cfg.runner.steps_per_env, num_envs, obs_dim, act_dim,
                                      self.device, obs_dim + priv_dim if priv_dim else 0)
        self.buffer = TransitionBuffer(cfg.critic.buffer_size if self.amp else 1,
                                       max(self.dim_x, 1), self.device)
        own = rank_seed(cfg.runner.seed, self.comm.rank)
        self.gen = torch.Generator().manual_seed(own)
        self.np_rng = np.random.default_rng(own)
        self.ppo = cfg.ppo
        self.returns = ReturnScaler(num_envs, cfg.ppo.gamma) if cfg.ppo.normalize_returns else None
        self.compiled = cfg.runner.compile and _can_compile()
        self.ppo_loss: Callable[..., Any] = torch.compile(ppo_loss) if self.compiled \
            else ppo_loss
        self.cp = cfg.critic
        self._pending: tuple[torch.Tensor, ...] | None = None

    # ------------------------------------------------------------------ acting
    def t(self, x: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(x, dtype=torch.float32, device=self.device)

    def _critic_input(self, o: torch.Tensor, priv: np.ndarray | None,
                      update: bool) -> torch.Tensor:
        """The value function's input: normalised observation [+ normalised privileged]."""
        if not self.priv_dim or priv is None:
            return o
        p = self.t(priv)
        if update:
            self.priv_norm.update(p, self.comm)
        return torch.cat([o, self.priv_norm(p)], dim=-1)

    def act(self, obs: np.ndarray, priv: np.ndarray | None = None) -> np.ndarray:
        """Sample actions (policy units) for raw observations; remembers the step for
        `process_step`. `priv`: privileged value inputs (asymmetric actor-critic)."""
        obs_t = self.t(obs)
        self.obs_norm.update(obs_t, self.comm)
        o = self.obs_norm(obs_t)
        c = self._critic_input(o, priv, update=True)
        with torch.no_grad():
            mean = self.ac.actor(o)
            noise = torch.randn(mean.shape, generator=self.gen).to(self.device)
            a = mean + self.ac.log_std.exp() * noise  # own generator: no global RNG state
            logp, value = self.ac.log_prob(mean, a), self.ac.value(c)
        self._pending = (o, a, logp, value, c)
        return a.cpu().numpy().astype(np.float64)

    def conditioned(self, x: np.ndarray, labels: np.ndarray | None) -> np.ndarray:
        """The critic's input for style transitions x (N, style (history + 1)) of motion
        labels `labels` (indices into reference.labels): x itself, or [one-hot label, x] for a
        label-conditioned critic (the newest frame stays last)."""
        if not self.n_cond:
            return x
        if labels is None:
            raise ValueError("critic_condition: label needs each transition's motion label")
        return np.concatenate([np.eye(self.n_cond)[np.asarray(labels)], x], axis=1)

    def style_reward(self, x: np.ndarray, labels: np.ndarray | None = None) -> torch.Tensor:
        """r^S of policy style transitions (N, style (history + 1)) whose commands were drawn
        for `labels` (read by a label-conditioned critic only); stores them for the critic."""
        xt = self.t(self.conditioned(x, labels))
        with torch.no_grad():
            r = style_reward(self.critic(xt), self.cp, self.style_offset(), self.style_scale())
        self.buffer.add(xt)
        return r

    def style_offset(self) -> float:
        """c of a centred r^S = exp(D - c); 0 when r^S is not centred."""
        if not self.cp.centered_reward:
            return 0.0
        return self.d_ref_mean if self.cp.center == "reference" else self.d_gen_mean

    def style_scale(self) -> float:
        """s of a standardised r^S = exp((D - c) / s): the running std of D on policy samples;
        1 when r^S is not standardised."""
        return max(self.d_gen_std, 1e-3) if self.cfg.critic.standardize else 1.0

    def process_step(self, reward: np.ndarray | torch.Tensor, done: np.ndarray,
                     timeout: np.ndarray, final_obs: np.ndarray | None = None,
                     final_priv: np.ndarray | None = None) -> None:
        """Store the step of the last `act`. A time-out (done by the clock, not by the task)
        bootstraps: r + gamma V(s), with s the final observation before the reset
        (`timeout_bootstrap: final`, when given) or the current one."""
        assert self._pending is not None, "process_step without act"
        o, a, logp, value, c = self._pending
        r_np = reward.cpu().numpy() if isinstance(reward, torch.Tensor) else np.asarray(reward)
        if self.returns is not None:
            r_np = self.returns.scale(r_np.astype(np.float64), done, self.comm)
        r = self.t(r_np) if self.returns is not None or not isinstance(reward, torch.Tensor) \
            else reward
        v_end = value
        if self.cfg.ppo.timeout_bootstrap == "final" and final_obs is not None and timeout.any():
            with torch.no_grad():
                c_end = self._critic_input(self.obs_norm(self.t(final_obs)), final_priv, False)
                v_end = self.ac.value(c_end)
        r = r + self.cfg.ppo.gamma * v_end * self.t(timeout.astype(np.float64))
        self.storage.add(o, a, logp, value, r, self.t(done.astype(np.float64)), c)
        self._pending = None

    def discard_step(self) -> None:
        """Forget the last `act` (a step taken only to fill the critic's buffer)."""
        self._pending = None

    def finish_rollout(self, last_obs: np.ndarray, last_priv: np.ndarray | None = None) -> None:
        with torch.no_grad():
            c = self._critic_input(self.obs_norm(self.t(last_obs)), last_priv, False)
            last = self.ac.value(c)
        self.storage.finish(last, self.cfg.ppo.gamma, self.cfg.ppo.lam)

    # ------------------------------------------------------------------ learning
    def update(self) -> dict[str, float]:
        """PPO epochs, then the motion critic's minibatches; raises on a non-finite loss."""
        ppo = ppo_update(self.ac, self.opt, self.storage, self.ppo, self.gen, self.ppo_loss,
                         self._symmetry if self.mirror is not None else None,
                         self.comm if self.comm.distributed else None)
        check_finite(self.comm, all(np.isfinite(v) for v in ppo.values()), "PPO loss")
        if self.cfg.policy.min_action_std is not None:  # the exploration floor
            with torch.no_grad():
                self.ac.log_std.clamp_(min=math.log(self.cfg.policy.min_action_std))
        out = {f"ppo/{k}": v for k, v in ppo.items()}
        return out | (self._update_critic() if self.amp else {})

    def _symmetry(self, o: torch.Tensor) -> torch.Tensor:
        assert self.mirror is not None
        return symmetry_loss(self.ac, o, self.obs_norm, self.mirror)

    def _update_critic(self) -> dict[str, float]:
        cfg, stats = self.cfg, dict[str, float]()
        assert self.reference is not None
        held = self.buffer.latest(cfg.critic.batch)  # this rollout's: not trained on yet
        held_ref, held_lab = self.reference.sample_labelled_transitions(
            self.np_rng, len(held), cfg.critic.history)
        held_ref = self.conditioned(held_ref, held_lab)
        heldout = heldout_rates(self.critic, self.t(held_ref), held, self.cp.loss, {
            lbl: torch.as_tensor(held_lab == i) for i, lbl in enumerate(self.reference.labels)
        }) if len(held) else {"heldout_accuracy": float("nan")}
        for _ in range(cfg.critic.updates):
            ref = self.t(self.conditioned(*self.reference.sample_labelled_transitions(
                self.np_rng, cfg.critic.batch, cfg.critic.history)))
            gen = self.buffer.sample(cfg.critic.batch, self.gen)
            self.critic.norm.update(torch.cat([ref, gen]), self.comm)
            loss, stats = critic_loss(self.critic, ref, gen, self.cp, self.gen)
            check_finite(self.comm, bool(torch.isfinite(loss)), "critic loss")
            self.critic_opt.zero_grad()
            loss.backward()
            self.comm.mean_grads(self.critic.net.parameters())
            self.critic_opt.step()
        if stats and self.comm.distributed:  # the running means of D: every rank's
            stats = {k: self.comm.mean_float(v) for k, v in stats.items()}
        if stats:
            self.d_ref_mean = 0.9 * self.d_ref_mean + 0.1 * stats["d_ref_mean"]
            self.d_gen_mean = 0.9 * self.d_gen_mean + 0.1 * stats["d_gen_mean"]
            self.d_gen_std = 0.9 * self.d_gen_std + 0.1 * stats["d_gen_std"]
        stats |= heldout
        if self.style_groups:  # what separates policy from reference, per feature group
            stats |= {f"w1_{k}": v for k, v in group_separation(self.critic, ref, gen,
                                                                 self.style_groups).items()}
        return {f"critic/{k}": v for k, v in stats.items()}

    def reseed(self, seed: int, iteration: int, attempt: int) -> None:
        """New (still seed-determined) sampling streams, e.g. for a retry after a rollback."""
        seed = rank_seed(seed, self.comm.rank)
        self.gen.manual_seed(seed * 1_000_003 + iteration * 101 + attempt)
        self.np_rng = np.random.default_rng([seed, iteration, attempt])

    def checksum(self) -> tuple[float, ...]:
        """Sums of the networks' weights and of the normalisers' statistics: equal on every
        rank of a data-parallel run (a check that they have not drifted apart)."""
        parts = (self.ac, self.critic, self.obs_norm, self.priv_norm)
        return tuple(float(sum(t.double().sum() for t in m.state_dict().values()))
                     for m in parts)

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict[str, Any]:
        out = {"ac": self.ac.state_dict(), "obs_norm": self.obs_norm.state_dict(),
               "priv_norm": self.priv_norm.state_dict(), "critic": self.critic.state_dict(),
               "opt": self.opt.state_dict(), "critic_opt": self.critic_opt.state_dict(),
               "gen": self.gen.get_state(), "np_rng": self.np_rng.bit_generator.state,
               "d_ref_mean": self.d_ref_mean, "d_gen_mean": self.d_gen_mean,
               "d_gen_std": self.d_gen_std}
        if self.returns is not None:
            out["return_scaler"] = self.returns.state()
        return out

    def load_state_dict(self, s: dict[str, Any]) -> None:
        self.ac.load_state_dict(s["ac"])
        self.obs_norm.load_state_dict(s["obs_norm"])
        if "priv_norm" in s:
            self.priv_norm.load_state_dict(s["priv_norm"])
        self.critic.load_state_dict(s["critic"])
        self.opt.load_state_dict(s["opt"])
        self.critic_opt.load_state_dict(s["critic_opt"])
        self.gen.set_state(s["gen"])
        self.np_rng.bit_generator.state = s["np_rng"]
        self.d_ref_mean = float(s.get("d_ref_mean", 0.0))
        self.d_gen_mean = float(s.get("d_gen_mean", 0.0))
        self.d_gen_std = float(s.get("d_gen_std", 1.0))
        if self.returns is not None and "return_scaler" in s:
            self.returns.load(s["return_scaler"])

    def policy(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic actions (the Gaussian's mean) for raw observations; no statistics
        are updated (evaluation)."""
        with torch.no_grad():
            return self.ac.actor(self.obs_norm(self.t(obs))).cpu().numpy().astype(np.float64)

    def buffer_state(self) -> tuple[torch.Tensor, int]:
        return self.buffer.data[:self.buffer.size].clone(), self.buffer.pos

    def load_buffer_state(self, data: torch.Tensor, pos: int) -> None:
        self.buffer.size = data.shape[0]
        self.buffer.data[:self.buffer.size] = data
        self.buffer.pos = pos

    def snapshot(self) -> dict[str, Any]:
        """A deep copy of the learning state (networks, optimisers, streams, buffer)."""
        return copy.deepcopy(self.state_dict()) | {"buffer": self.buffer_state()}

    def restore(self, snap: dict[str, Any]) -> None:
        self.load_state_dict(copy.deepcopy(snap))
        self.load_buffer_state(*snap["buffer"])


def param_groups(ac: ActorCritic, lr: float, value_lr: float | None) -> list[dict[str, Any]]:
    """Adam's parameter groups: one adaptive group (the KL rule steps its rate), or, with a
    value rate, the log-std, the actor and the value function at `value_lr` (not adaptive),
    in `named_parameters` order so that the optimiser's state indices stay those names'."""
    if value_lr is None:
        return [{"params": list(ac.parameters()), "lr": lr, "adaptive": True}]
    return [{"params": [ac.log_std], "lr": lr, "adaptive": True},
            {"params": list(ac.actor.parameters()), "lr": lr, "adaptive": True},
            {"params": list(ac.critic.parameters()), "lr": value_lr, "adaptive": False}]
