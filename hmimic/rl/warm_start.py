"""A new run that starts from another run's networks: the common warm start of ablations.

The networks, observation normalisers, motion critic and return scale are taken over; the
iteration and sample counters, the environments and the optimisers start afresh (the optimiser
moments of a remapped layer would no longer fit it). Where the new config maps actions to joint
targets differently (target = offset + scale * a: `action_scale`, `action_offset`), the actor's
output layer and log-std are rewritten so that the warm-started policy commands exactly the
same joint targets, with the same spread in radians, as the one it came from.

The motion critic is taken over only under the same adversarial loss: its output means a logit
under `bce`, a regression onto +-1 under `lsgan` and an unbounded score under `wgan`/`wgan-sb`,
so a comparison of losses from one warm start (the paper's Fig. 5) starts each loss's critic,
and its running means of D, afresh.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn

from hmimic.rl.networks import ActorCritic

#: the algorithm state a warm start takes over (the rest of a checkpoint starts afresh)
TAKEN = ("ac", "obs_norm", "priv_norm", "critic", "return_scaler", "d_ref_mean", "d_gen_mean",
         "d_gen_std")


def output_layer(ac: ActorCritic) -> nn.Linear:
    layers = [m for m in ac.actor.modules() if isinstance(m, nn.Linear)]
    return layers[-1]


@torch.no_grad()
def remap_actions(ac: ActorCritic, scale_old_q: Any, offset_old_q: np.ndarray,
                  scale_new_q: Any, offset_new_q: np.ndarray) -> None:
    """In place: a_new = (offset_old + scale_old a_old - offset_new) / scale_new, per joint
    (scales: one number or one per joint), for the mean (output layer) and the log-std, so
    offset_new + scale_new a_new = offset_old + scale_old a_old for every observation."""
    n = len(offset_new_q)
    s_old = np.broadcast_to(np.asarray(scale_old_q, dtype=float), (n,))
    s_new = np.broadcast_to(np.asarray(scale_new_q, dtype=float), (n,))
    k = torch.as_tensor(s_old / s_new, dtype=torch.float32)
    shift = torch.as_tensor((np.asarray(offset_old_q) - np.asarray(offset_new_q)) / s_new,
                            dtype=torch.float32)
    lin = output_layer(ac)
    lin.weight.mul_(k[:, None])
    lin.bias.mul_(k).add_(shift)
    ac.log_std.add_(torch.log(k).reshape(ac.log_std.shape))


def mapping_changed(scale_old_q: Any, offset_old_q: np.ndarray, scale_new_q: Any,
                    offset_new_q: np.ndarray) -> bool:
    n = len(offset_new_q)
    return not (np.array_equal(np.broadcast_to(np.asarray(scale_old_q, dtype=float), (n,)),
                               np.broadcast_to(np.asarray(scale_new_q, dtype=float), (n,)))
                and np.array_equal(np.asarray(offset_old_q), np.asarray(offset_new_q)))


def take_over(alg: Any, state: dict[str, Any], critic: bool = True) -> list[str]:
    """Load the TAKEN parts of a checkpoint's algorithm state into `alg` (shapes must match:
    a mismatch raises ValueError naming the part); `critic=False` leaves the motion critic and
    its running means of D as initialised. Returns the names taken."""
    taken: list[str] = []
    for name in ("ac", "obs_norm", "priv_norm", "critic"):
        if name not in state or (name == "critic" and not critic):
            continue
        try:
            getattr(alg, name).load_state_dict(state[name])
        except RuntimeError as e:
            first = str(e).strip().splitlines()[-1].strip()
            raise ValueError(f"{name}: the networks differ ({first})") from None
        taken.append(name)
    if getattr(alg, "returns", None) is not None and "return_scaler" in state:
        alg.returns.load(state["return_scaler"])
        taken.append("return_scaler")
    if not critic:
        return taken
    running = {"d_ref_mean": 0.0, "d_gen_mean": 0.0, "d_gen_std": 1.0}  # centred r^S
    for name, default in running.items():  # older checkpoints lack d_gen_std: its default
        setattr(alg, name, float(state.get(name, default)))
    return taken + [n for n in running if n in state]


def widen_observation(state: dict[str, Any], new_obs_dim: int) -> tuple[dict[str, Any], int]:
    """A checkpoint whose policy saw the first k entries of the new observation (terms
    appended since, e.g. a gait clock): zero weight columns for the new entries in the
    actor's and the value function's first layers (inserted after the observation's k, before
    any privileged value inputs), normaliser mean 0 and variance 1 for them, so both networks
    compute what they did and can learn to use the new inputs. Returns the new state (the
    given one is not changed) and the entries added (0: nothing to widen)."""
    old = int(state["obs_norm"]["mean"].shape[-1])
    add = new_obs_dim - old
    if add <= 0:
        return state, 0
    ac = dict(state["ac"])
    for key in ("actor.0.weight", "critic.0.weight"):
        w = ac[key]
        ac[key] = torch.cat([w[:, :old], w.new_zeros(w.shape[0], add), w[:, old:]], dim=1)
    norm = dict(state["obs_norm"])
    norm["mean"] = torch.cat([norm["mean"], norm["mean"].new_zeros(add)])
    norm["var"] = torch.cat([norm["var"], norm["var"].new_ones(add)])
    return {**state, "ac": ac, "obs_norm": norm}, add


@torch.no_grad()
def raise_std(ac: ActorCritic, floor: float) -> list[float]:
    """In place: every joint's action std becomes max(std, floor); returns the new stds."""
    ac.log_std.clamp_(min=float(np.log(floor)))
    return ac.log_std.exp().tolist()
