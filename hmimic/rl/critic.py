"""Adversarial motion critic D on N+1 stacked 78-d style features, its four losses and the
style reward.

    bce     (AMP/GAIL)  BCE(D(x_r), 1) + BCE(D(x_g), 0) + w_gp/2 E|grad D(x_r)|^2,
                        r^S = -log(1 - sigmoid(D)), clipped
    lsgan   (AMP)       E(D(x_r) - 1)^2 + E(D(x_g) + 1)^2 + w_gp/2 E|grad D(x_r)|^2,
                        r^S = max(0, 1 - (D - 1)^2 / 4)
    wgan                -E D(x_r) + E D(x_g) + lambda E(|grad D(x^)| - 1)^2,   x^ interpolates
    wgan-sb (HumanMimic) -E tanh(eta D(x_r)) + E tanh(eta D(x_g))
                        + lambda E max(0, |grad D(x^)| - 1)^2
    Wasserstein losses: r^S = exp(D), as in the paper (D clamped at `max_logit` against overflow).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
import torch.nn.functional as F  # noqa: N812
from torch import nn

from hmimic.rl.networks import Normalizer, mlp

if TYPE_CHECKING:  # the critic reads its section of the training config
    from hmimic.rl.config import CriticConfig


class MotionCritic(nn.Module):
    def __init__(self, in_dim: int, hidden: tuple[int, ...]):
        super().__init__()
        self.norm = Normalizer(in_dim)
        self.net = mlp(in_dim, hidden, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(self.norm(x)).squeeze(-1)


def _penalised(critic: MotionCritic, x: torch.Tensor, space: str) -> tuple[
        torch.Tensor, torch.Tensor]:
    """(the input the gradient is taken at, D there). `x` is in `space`: raw features, or the
    normalised ones the network sees (AMP implementations penalise there, so a feature's
    spread does not decide how much D may vary along it)."""
    x = x.detach().requires_grad_(True)
    return x, (critic.net(x).squeeze(-1) if space == "normalized" else critic(x))


def _in_space(critic: MotionCritic, x: torch.Tensor, space: str) -> torch.Tensor:
    return critic.norm(x) if space == "normalized" else x


def gradient_penalty(critic: MotionCritic, x: torch.Tensor, one_sided: bool,
                     space: str = "raw") -> tuple[torch.Tensor, torch.Tensor]:
    """E (|grad D(x)| - 1)^2 (or its one-sided max(0, .) form) and the gradient norms; `x`
    (and the gradient) in `space`: raw or normalized features."""
    x, out = _penalised(critic, x, space)
    (grad,) = torch.autograd.grad(out.sum(), x, create_graph=True)
    norm = grad.norm(dim=-1)
    gap = norm - 1.0
    if one_sided:
        gap = torch.clamp(gap, min=0.0)
    return (gap**2).mean(), norm


class CriticLoss:
    """One adversarial loss: its main term, its gradient penalty, the rule that calls a sample
    reference or policy, and the style reward r^S it turns D into. Subclasses are registered
    by name in LOSSES; nothing else switches on the loss's name."""

    name: str = ""
    #: whether r^S may be computed on a shifted D (centered_style_reward); lsgan's reward
    #: 1 - (D - 1)^2 / 4 peaks at D = 1, so a shifted D would pay most below the reference
    centrable: bool = True

    def main(self, d_r: torch.Tensor, d_g: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        raise NotImplementedError

    def penalty(self, critic: MotionCritic, ref: torch.Tensor, gen: torch.Tensor,
                p: CriticConfig, generator: torch.Generator | None
                ) -> tuple[torch.Tensor, torch.Tensor]:
        """(the gradient penalty, unweighted; the gradient norms)."""
        raise NotImplementedError

    def penalty_weight(self, p: CriticConfig) -> float:
        """What the penalty is multiplied by in the critic's loss."""
        raise NotImplementedError

    def midpoint(self, d_r: torch.Tensor, d_g: torch.Tensor) -> float:
        """The decision threshold on D: above it a sample is called reference."""
        raise NotImplementedError

    def accuracy(self, d_r: torch.Tensor, d_g: torch.Tensor) -> float:
        raise NotImplementedError

    def reward(self, d: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        raise NotImplementedError


class _LogitLoss(CriticLoss):
    """bce and lsgan: D is a logit-like score around 0; the penalty is w_gp/2 E|grad D(x_r)|^2
    on reference samples."""

    def penalty(self, critic: MotionCritic, ref: torch.Tensor, gen: torch.Tensor,
                p: CriticConfig, generator: torch.Generator | None
                ) -> tuple[torch.Tensor, torch.Tensor]:
        x, d_x = _penalised(critic, _in_space(critic, ref, p.gp_space), p.gp_space)
        (grad,) = torch.autograd.grad(d_x.sum(), x, create_graph=True)
        norm = grad.norm(dim=-1)
        return (norm**2).mean(), norm

    def penalty_weight(self, p: CriticConfig) -> float:
        return 0.5 * p.gp_weight

    def midpoint(self, d_r: torch.Tensor, d_g: torch.Tensor) -> float:
        return 0.0

    def accuracy(self, d_r: torch.Tensor, d_g: torch.Tensor) -> float:
        return float(0.5 * ((d_r > 0).float().mean() + (d_g < 0).float().mean()))


class Bce(_LogitLoss):
    name = "bce"

    def main(self, d_r: torch.Tensor, d_g: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        return (F.binary_cross_entropy_with_logits(d_r, torch.ones_like(d_r))
                + F.binary_cross_entropy_with_logits(d_g, torch.zeros_like(d_g)))

    def reward(self, d: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        prob = torch.sigmoid(d)
        return torch.clamp(-torch.log(torch.clamp(1 - prob, min=1e-6)), max=p.bce_reward_clip)


class Lsgan(_LogitLoss):
    name = "lsgan"
    centrable = False

    def main(self, d_r: torch.Tensor, d_g: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        return ((d_r - 1.0) ** 2).mean() + ((d_g + 1.0) ** 2).mean()

    def reward(self, d: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        return torch.clamp(1.0 - 0.25 * (d - 1.0) ** 2, min=0.0)


class Wgan(CriticLoss):
    """D an unbounded score; the penalty lambda E(|grad D(x^)| - 1)^2 at interpolates x^;
    samples called by the nearer of the two means of D; r^S = exp(D)."""

    name = "wgan"
    one_sided = False

    def main(self, d_r: torch.Tensor, d_g: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        return -d_r.mean() + d_g.mean()

    def penalty(self, critic: MotionCritic, ref: torch.Tensor, gen: torch.Tensor,
                p: CriticConfig, generator: torch.Generator | None
                ) -> tuple[torch.Tensor, torch.Tensor]:
        alpha = torch.rand(ref.shape[0], 1, generator=generator).to(ref.device)  # CPU stream
        # interpolate where the penalty acts
        x_hat = (alpha * _in_space(critic, ref, p.gp_space)
                 + (1 - alpha) * _in_space(critic, gen, p.gp_space))
        return gradient_penalty(critic, x_hat, self.one_sided, p.gp_space)

    def penalty_weight(self, p: CriticConfig) -> float:
        return p.gp_weight

    def midpoint(self, d_r: torch.Tensor, d_g: torch.Tensor) -> float:
        return float(0.5 * (d_r.mean() + d_g.mean()))

    def accuracy(self, d_r: torch.Tensor, d_g: torch.Tensor) -> float:
        return float(0.5 * ((d_r > d_g.mean()).float().mean()
                            + (d_g < d_r.mean()).float().mean()))

    def reward(self, d: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        return torch.exp(torch.clamp(d, max=p.max_logit))


class WganSb(Wgan):
    """HumanMimic's soft boundary: tanh(eta D) in the main term, the penalty one-sided."""

    name = "wgan-sb"
    one_sided = True

    def main(self, d_r: torch.Tensor, d_g: torch.Tensor, p: CriticConfig) -> torch.Tensor:
        return -torch.tanh(p.eta * d_r).mean() + torch.tanh(p.eta * d_g).mean()


#: the registry: a loss's name (TrainConfig.loss, --loss) -> its object
LOSSES: dict[str, CriticLoss] = {c.name: c() for c in (Bce, Lsgan, Wgan, WganSb)}


def critic_loss(critic: MotionCritic, ref: torch.Tensor, gen: torch.Tensor, p: CriticConfig,
                generator: torch.Generator | None = None) -> tuple[torch.Tensor, dict[str, float]]:
    lo = LOSSES[p.loss]
    d_r, d_g = critic(ref), critic(gen)
    if isinstance(lo, _LogitLoss):  # the order of the draws and sums as recorded (golden test)
        main = lo.main(d_r, d_g, p)
        gp, norm = lo.penalty(critic, ref, gen, p, generator)
    else:
        gp, norm = lo.penalty(critic, ref, gen, p, generator)
        main = lo.main(d_r, d_g, p)
    loss = main + lo.penalty_weight(p) * gp
    stats: dict[str, float] = {"accuracy": lo.accuracy(d_r, d_g)}
    dr, dg = d_r.detach(), d_g.detach()
    loss_v, main_v, gp_v = float(loss.detach()), float(main.detach()), float(gp.detach())
    stats |= {"critic_loss": loss_v, "critic_main": main_v, "grad_penalty": gp_v,
              "grad_norm_mean": float(norm.detach().mean()),
              "penalty_active_fraction": float((norm.detach() > 1.0).float().mean()),
              "d_ref_mean": float(dr.mean()), "d_ref_std": float(dr.std()),
              "d_ref_min": float(dr.min()), "d_ref_max": float(dr.max()),
              "d_gen_mean": float(dg.mean()), "d_gen_std": float(dg.std()),
              "d_gen_min": float(dg.min()), "d_gen_max": float(dg.max()),
              "critic_gap": float(dr.mean() - dg.mean())}
    return loss, stats


def group_separation(critic: MotionCritic, ref: torch.Tensor, gen: torch.Tensor,
                     groups: dict[str, slice]) -> dict[str, float]:
    """Per feature group, how far policy samples are from reference samples where the critic
    looks: the 1-D Wasserstein-1 distance of each normalised feature of the newest frame
    (equal-size samples: mean |sorted ref - sorted gen|), averaged over the group."""
    with torch.no_grad():
        n, dim = min(len(ref), len(gen)), ref.shape[1]
        z_r, z_g = critic.norm(ref[:n]), critic.norm(gen[:n])
        frame = max(s.stop for s in groups.values())  # one frame's width
        w1 = (z_r[:, dim - frame:].sort(0).values - z_g[:, dim - frame:].sort(0).values
              ).abs().mean(0)
        return {name: float(w1[sl].mean()) for name, sl in groups.items()}


def heldout_accuracy(critic: MotionCritic, ref: torch.Tensor, gen: torch.Tensor,
                     loss: str) -> float:
    """Accuracy on samples the critic has not trained on (the newest rollout's transitions and
    fresh reference ones), by the loss's own rule: D > 0 is "reference" for bce / lsgan; for the
    Wasserstein losses a sample is called by the nearer of the two means of D."""
    return heldout_rates(critic, ref, gen, loss)["heldout_accuracy"]


def heldout_rates(critic: MotionCritic, ref: torch.Tensor, gen: torch.Tensor, loss: str,
                  ref_groups: dict[str, torch.Tensor] | None = None) -> dict[str, float]:
    """heldout_accuracy, and its two sides: the fraction of policy samples called policy
    (`heldout_policy_called_policy`: 1.0 means no policy sample passes for reference) and, per
    reference label (boolean masks over `ref`), the fraction called reference. An accuracy
    below 1 can come from either side: reference frames the critic scores low (a spread stand
    label) do not mean that the policy's motion passes for the reference's. `heldout_auc`, the
    chance that a reference sample scores above a policy sample (ties half), needs no
    threshold: 1.0 is a critic that ranks every reference frame above every policy one; per
    label, `heldout_auc_<label>` ranks that label's reference frames against every policy
    sample (which gait gives the policy away)."""
    with torch.no_grad():
        d_r, d_g = critic(ref), critic(gen)
        mid = LOSSES[loss].midpoint(d_r, d_g)
        ref_ok, gen_ok = (d_r > mid).float(), (d_g < mid).float()
        out = {"heldout_accuracy": float(0.5 * (ref_ok.mean() + gen_ok.mean())),
               "heldout_policy_called_policy": float(gen_ok.mean()),
               "heldout_auc": float((d_r[:, None] > d_g[None]).float().mean()
                                    + 0.5 * (d_r[:, None] == d_g[None]).float().mean())}
        for name, mask in (ref_groups or {}).items():
            if bool(mask.any()):
                m = mask.to(ref_ok.device)
                out[f"heldout_ref_called_ref_{name}"] = float(ref_ok[m].mean())
                out[f"heldout_auc_{name}"] = _auc(d_r[m], d_g)
        return out


def _auc(d_r: torch.Tensor, d_g: torch.Tensor) -> float:
    """The chance that a reference sample scores above a policy sample (ties half)."""
    return float((d_r[:, None] > d_g[None]).float().mean()
                 + 0.5 * (d_r[:, None] == d_g[None]).float().mean())


def style_reward(d: torch.Tensor, p: CriticConfig, offset: float = 0.0,
                 scale: float = 1.0) -> torch.Tensor:
    """r^S from critic outputs (no gradient); `offset` is subtracted from D first and the
    difference divided by `scale` (a centred D: its running mean on reference or on policy
    samples; a standardised one: also over the running std of D on policy samples)."""
    d = (d - offset) / scale
    with torch.no_grad():
        return LOSSES[p.loss].reward(d, p)


class TransitionBuffer:
    """Circular buffer of policy transitions (critic inputs) on the training device."""

    def __init__(self, capacity: int, dim: int, device: torch.device):
        self.data = torch.zeros(capacity, dim, device=device)
        self.capacity, self.size, self.pos = capacity, 0, 0

    def add(self, x: torch.Tensor) -> None:
        n = x.shape[0]
        idx = (torch.arange(n, device=x.device) + self.pos) % self.capacity
        self.data[idx] = x
        self.pos = (self.pos + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def latest(self, n: int) -> torch.Tensor:
        """The `n` most recently added transitions (fewer if the buffer holds fewer)."""
        n = min(n, self.size)
        idx = (torch.arange(-n, 0, device=self.data.device) + self.pos) % self.capacity
        return self.data[idx]

    def sample(self, n: int, generator: torch.Generator) -> torch.Tensor:
        idx = torch.randint(0, self.size, (n,), generator=generator)
        return self.data[idx.to(self.data.device)]
