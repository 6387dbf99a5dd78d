"""The env's events as named terms (after mjlab's event manager): each a set of hooks the env
runs at fixed points of its loop, listed by name in `env.events` and run in that order.

Hooks (each optional): `startup(env)` once the env is built; `step(env)` before each physics
step; `episode_end(env, ends)` before the resets of the environments whose episode ended;
`reset(env, ids)` at the end of a reset, after the state, command and ramp are set. Their
parameters are the config's (`env.randomization`): `push` kicks the base (`pushes`,
`push_interval_s`, `push_velocity_m_s`, the push curriculum), `physics` draws each
environment's physics (`enabled`, `per_episode`, the ranges, `pool_size`). Both draw from the
env's one generator, so their order is part of the stream: the default list keeps the order
these draws have always had (bit-identical resumes).

Adding an event is one function (or a few) here and one config line:

    @event_term("lift", step=True)
    def lift(env, hook, *args):   # hook: "startup" | "step" | "episode_end" | "reset"
        ...

    env: {events: [push, physics, lift]}
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hmimic.sim.env import VecEnv

Ids = NDArray[np.intp]
HOOKS = ("startup", "step", "episode_end", "reset")


@dataclass(frozen=True)
class EpisodeEnds:
    """The environments whose episode ends this step (before their resets)."""

    fell: Ids  # fallen (not unstable)
    timed_out: Ids  # reached the episode's length without falling
    done: Ids  # every environment reset now (falls, time-outs and unstable states)


EventFn = Callable[..., None]


@dataclass(frozen=True)
class EventTerm:
    name: str
    func: EventFn  # func(env, hook, *args), called for each hook in `hooks`
    hooks: frozenset[str]


#: name -> event; `env.events` lists which run, in order.
EVENT_TERMS: dict[str, EventTerm] = {}


def event_term(name: str, **hooks: bool) -> Callable[[EventFn], EventFn]:
    """Register `func(env, hook, *args)` as the event `name`, run at the hooks set True."""
    unknown = sorted(set(hooks) - set(HOOKS))
    if unknown:
        raise ValueError(f"event {name!r}: unknown hook {unknown[0]!r}; valid: {HOOKS}")

    def register(func: EventFn) -> EventFn:
        if name in EVENT_TERMS:
            raise ValueError(f"event {name!r} is registered twice")
        EVENT_TERMS[name] = EventTerm(name, func, frozenset(k for k, on in hooks.items() if on))
        return func
    return register


def run_events(env: VecEnv, hook: str, *args: Any) -> None:
    """The listed events' `hook`, in config order."""
    for name in env.cfg.events:
        ev = EVENT_TERMS[name]
        if hook in ev.hooks:
            ev.func(env, hook, *args)


@event_term("push", step=True, episode_end=True, reset=True)
def push(env: VecEnv, hook: str, *args: Any) -> None:
    """Base-velocity kicks (sim.randomization.Pushes): scheduled at reset, applied when due
    before the physics step, the curriculum's level moved at the episode's end."""
    if hook == "reset":
        env.pushes.schedule(env.rng, args[0])
    elif hook == "step":
        env.pushes.apply(env.rng, env.steps, env.kick)
    else:
        ends: EpisodeEnds = args[0]
        env.pushes.end_episodes(ends.fell, ends.timed_out)


@event_term("physics", startup=True, episode_end=True)
def physics(env: VecEnv, hook: str, *args: Any) -> None:
    """Randomised physics (sim.randomization): drawn for every environment at start-up and,
    with `per_episode`, anew for each episode (from the variant pool where there is one)."""
    rc = env.cfg.randomization
    if not rc.enabled:
        return
    if hook == "startup":
        if env.pool is not None:
            env.pool.start(env.rng, env.nominal, rc)
            env.models = env.pool.models()
            env.models_changed()
        else:
            env.randomize(np.arange(env.n))
        return
    ends: EpisodeEnds = args[0]
    if rc.per_episode:
        if env.pool is not None:
            env.pool.reassign(env.rng, ends.done, env.nominal, rc)
            env.models = env.pool.models()
            env.models_changed()
        else:
            env.randomize(ends.done)


DEFAULT_EVENTS: tuple[str, ...] = ("push", "physics")
