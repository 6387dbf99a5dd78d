"""A new run that starts from another run's networks: the common warm start of ablations.

The networks, observation normalisers, motion critic and return scale are taken over; the
iteration and sample counters, the environments and the optimisers start afresh (the optimiser
moments of a remapped layer would no longer fit it). Where the new config maps actions to joint
targets differently (target = offset + scale * a: `action_scale`, `action_offset`), the actor's
output layer and log-std are rewritten so that the warm-started policy commands exactly the
same joint targets, with the same spread in radians, as the one it came from.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn

from hmimic.rl.networks import ActorCritic

#: the algorithm state a warm start takes over (the rest of a checkpoint starts afresh)
TAKEN = ("ac", "obs_norm", "priv_norm", "critic", "return_scaler", "d_ref_mean", "d_gen_mean")


def output_layer(ac: ActorCritic) -> nn.Linear:
    layers = [m for m in ac.actor.modules() if isinstance(m, nn.Linear)]
    return layers[-1]


@torch.no_grad()
def remap_actions(ac: ActorCritic, scale_old: float, offset_old_q: np.ndarray,
                  scale_new: float, offset_new_q: np.ndarray) -> None:
    """In place: a_new = (offset_old + scale_old a_old - offset_new) / scale_new, for the mean
    (output layer) and the log-std, so offset_new + scale_new a_new = offset_old + scale_old
    a_old for every observation."""
    k = scale_old / scale_new
    shift = torch.as_tensor((np.asarray(offset_old_q) - np.asarray(offset_new_q)) / scale_new,
                            dtype=torch.float32)
    lin = output_layer(ac)
    lin.weight.mul_(k)
    lin.bias.mul_(k).add_(shift)
    ac.log_std.add_(float(np.log(k)))


def mapping_changed(scale_old: float, offset_old_q: np.ndarray, scale_new: float,
                    offset_new_q: np.ndarray) -> bool:
    return scale_old != scale_new or not np.array_equal(np.asarray(offset_old_q),
                                                        np.asarray(offset_new_q))


def take_over(alg: Any, state: dict[str, Any]) -> list[str]:
    """Load the TAKEN parts of a checkpoint's algorithm state into `alg` (shapes must match:
    a mismatch raises ValueError naming the part); returns the names taken."""
    taken: list[str] = []
    for name in ("ac", "obs_norm", "priv_norm", "critic"):
        if name not in state:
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
    for name in ("d_ref_mean", "d_gen_mean"):  # the critic's running means (centred r^S)
        setattr(alg, name, float(state.get(name, 0.0)))
    return taken + ["d_ref_mean", "d_gen_mean"]
