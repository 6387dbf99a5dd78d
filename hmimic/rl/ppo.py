"""PPO update (clipped surrogate, clipped value loss, entropy bonus, KL-adaptive step size)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import torch

from hmimic.rl.distributed import Comm
from hmimic.rl.networks import ActorCritic
from hmimic.rl.storage import Batch, RolloutStorage

if TYPE_CHECKING:  # the update reads its section of the training config
    from hmimic.rl.config import PpoConfig


def ppo_loss(ac: ActorCritic, b: Batch, clip: float, value_coef: float, entropy_coef: float,
             value_clip: float | None = None, normalize_advantages: bool = True
             ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Loss of one minibatch, and its surrogate, value loss, entropy and KL(old || new).
    `value_clip`: the value prediction may move at most this far from the rollout's (in return
    units), None: an unclipped squared error. `normalize_advantages=False`: the batch's
    advantages are normalised already (over every rank's minibatch, hmimic.rl.distributed)."""
    adv = (b.advantages - b.advantages.mean()) / (b.advantages.std() + 1e-8) \
        if normalize_advantages else b.advantages
    log_prob = ac.log_prob(ac.actor(b.obs), b.actions)
    ratio = torch.exp(log_prob - b.log_probs)
    surrogate = -torch.min(ratio * adv, torch.clamp(ratio, 1 - clip, 1 + clip) * adv).mean()
    value = ac.value(b.obs if b.critic_obs is None else b.critic_obs)
    if value_clip is None:
        value_loss = ((value - b.returns) ** 2).mean()
    else:
        v_clip = b.values + (value - b.values).clamp(-value_clip, value_clip)
        value_loss = torch.max((value - b.returns) ** 2, (v_clip - b.returns) ** 2).mean()
    entropy = ac.entropy()
    loss = surrogate + value_coef * value_loss - entropy_coef * entropy
    with torch.no_grad():  # the unbiased non-negative "k3" estimate
        log_ratio = log_prob - b.log_probs
        kl = ((torch.exp(log_ratio) - 1.0) - log_ratio).mean()
    return loss, surrogate, value_loss, entropy, kl


LossFn = Callable[..., tuple[torch.Tensor, ...]]
SymmetryFn = Callable[[torch.Tensor], torch.Tensor]  # normalised observations -> L_sym


def _loss(ac: ActorCritic, b: Batch, p: PpoConfig, loss_fn: LossFn, comm: Comm
          ) -> tuple[torch.Tensor, ...]:
    """One minibatch's loss terms; over several ranks the advantages are normalised over all
    their minibatches and the KL is the ranks' mean."""
    if not comm.distributed:
        return loss_fn(ac, b, p.clip, p.value_coef, p.entropy_coef, p.value_clip)
    b = b._replace(advantages=comm.normalize(b.advantages))
    loss, surrogate, value_loss, entropy, kl = loss_fn(ac, b, p.clip, p.value_coef,
                                                       p.entropy_coef, p.value_clip, False)
    return loss, comm.mean(surrogate), comm.mean(value_loss), entropy, comm.mean(kl)


def ppo_update(ac: ActorCritic, opt: torch.optim.Optimizer, storage: RolloutStorage,
               p: PpoConfig, generator: torch.Generator, loss_fn: LossFn = ppo_loss,
               symmetry: SymmetryFn | None = None, comm: Comm | None = None
               ) -> dict[str, float]:
    """Epochs x minibatches of clipped-surrogate steps; loss_fn may be a compiled ppo_loss.
    With `symmetry` and p.symmetry_loss > 0 each step also descends p.symmetry_loss * L_sym
    of the minibatch's observations (logged unweighted as "symmetry"). With `comm` over several
    ranks (each its own environments) the gradients are averaged over them before clipping."""
    comm = comm or Comm()
    stats = {"surrogate": 0.0, "value_loss": 0.0, "entropy": 0.0, "kl": 0.0}
    use_sym = symmetry is not None and p.symmetry_loss > 0
    if use_sym:
        stats["symmetry"] = 0.0
    n = 0
    for _ in range(p.epochs):
        kls = []
        for b in storage.minibatches(p.minibatches, generator):
            loss, surrogate, value_loss, entropy, kl = _loss(ac, b, p, loss_fn, comm)
            if p.desired_kl is not None and p.kl_per == "minibatch":
                _adapt_lr(opt, float(kl), p)
            kls.append(float(kl))
            if use_sym:
                assert symmetry is not None
                sym = symmetry(b.obs)
                loss = loss + p.symmetry_loss * sym
                stats["symmetry"] += float(sym.detach())
            opt.zero_grad()
            loss.backward()
            comm.mean_grads(ac.parameters())
            torch.nn.utils.clip_grad_norm_(ac.parameters(), p.max_grad_norm)
            opt.step()
            for k, v in (("surrogate", surrogate), ("value_loss", value_loss),
                         ("entropy", entropy), ("kl", kl)):
                stats[k] += float(v.detach())
            n += 1
        if p.desired_kl is not None and p.kl_per == "epoch" and kls:
            _adapt_lr(opt, sum(kls) / len(kls), p)  # one step per epoch, on its mean KL
    return {k: v / max(n, 1) for k, v in stats.items()} | {"lr": opt.param_groups[0]["lr"]}


def _adapt_lr(opt: torch.optim.Optimizer, kl: float, p: PpoConfig) -> None:
    """rsl_rl's rule: divide the rate by 1.5 above 2 x the target KL, multiply below half; on
    the groups not marked `adaptive: False` (a fixed-rate value function keeps its rate)."""
    assert p.desired_kl is not None
    groups = [g for g in opt.param_groups if g.get("adaptive", True)]
    lr = groups[0]["lr"]
    if kl > 2.0 * p.desired_kl:
        lr = max(p.lr_min, lr / 1.5)
    elif 0 < kl < p.desired_kl / 2.0:
        lr = min(p.lr_max, lr * 1.5)
    for g in groups:
        g["lr"] = lr
