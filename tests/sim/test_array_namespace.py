"""The env's terms are written once, against the array API (hmimic.sim.xp): the same functions
on torch tensors give what they give on NumPy arrays (float64, to rounding: torch's exp and
norms may differ in the last bit), as tensors of the input's device. The reference is the
NumPy path, which the kept policies' goldens hold bit for bit."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from hmimic.sim import obs_terms as O
from hmimic.sim import reward_terms as T
from hmimic.sim import rewards as R
from hmimic.sim import spaces as S
from hmimic.sim import terminations as K
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.terrain import terrain_height
from hmimic.sim.xp import TORCH, array_namespace
from hmimic.stages._sim import load_reference


def _t(x):
    """The same values as a torch tensor (bool, int and float64 kept)."""
    return torch.from_numpy(np.ascontiguousarray(x)) if isinstance(x, np.ndarray) else x


def _same(np_out, t_out):
    assert isinstance(t_out, torch.Tensor), type(t_out)
    assert t_out.dtype == torch.from_numpy(np.asarray(np_out)).dtype
    np.testing.assert_allclose(t_out.numpy(), np_out, rtol=1e-12, atol=1e-14)


def _both(func, *args):
    _same(func(*args), func(*(_t(a) for a in args)))


def test_the_namespace_is_numpy_for_arrays_and_torch_for_tensors():
    assert array_namespace(np.zeros(2), 1.0, None) is np
    assert array_namespace(np.zeros(2), torch.zeros(2)) is TORCH
    assert TORCH.linalg.vector_norm(torch.ones(2, 2), axis=-1).shape == (2,)


def test_every_pure_reward_and_termination_function_agrees_on_torch():
    rng = np.random.default_rng(0)
    n, j = 7, 5
    a, b, c = (rng.normal(size=(n, j)) for _ in range(3))
    feet = rng.normal(size=(n, 2))
    contact = rng.random((n, 2)) < 0.5
    moving = rng.random(n) < 0.5
    _both(lambda x, y: R.linear_tracking(x, y, 1.0, 0.25, 0.1), a[:, :2], b[:, :2])
    _both(lambda x, y: R.yaw_tracking(x, y, 0.5, 0.25, 0.1), a[:, 0], b[:, 0])
    _both(R.action_rate, a, b)
    _both(R.action_jerk, a, b, c)
    _both(R.torque, a)
    _both(lambda x, y: R.joint_acceleration(x, y, 0.02), a, b)
    _both(lambda x, y: R.low_pass(x, y, 0.02, 0.5), a, b)
    _both(lambda x, t, m: R.feet_air_time(x, t, 0.4, m), np.abs(feet), contact, moving)
    _both(R.feet_slip, rng.normal(size=(n, 2, 2)), contact)
    _both(lambda e, s: R.capture(e, s, 0.25), np.abs(feet[:, 0]), moving)
    _both(lambda p, k: R.gait_contact(p, k, 0.55), rng.random((n, 2)), contact)
    _both(lambda h, k: R.swing_height(h, k, 0.1), feet, contact)
    _both(R.pd_torque, a, b, c, np.full(j, 300.0), np.full(j, 10.0), np.full(j, 50.0))
    _both(lambda x, y: R.compose({"x": x, "y": y}, {"y": 0.5, "x": -2.0}), a[:, 0], b[:, 0])
    state = rng.normal(size=(n, 9))
    state[2, 4] = np.nan
    _both(lambda s, v, t: K.unstable(s, v, t, 0.02, 1.0), state, b, np.zeros(n))
    conds = K.terminations(K.DEFAULT_TERMINATIONS, feet[:, 0], 0.0, contact[:, 0] * 1.0)
    _both(lambda x, y: K.any_of({"a": x, "b": y}, n), *conds.values())


def test_the_layout_helpers_agree_on_torch():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(6, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    v = rng.normal(size=(6, 3))
    _both(S.quat_rotate, q, v)
    _both(S.quat_rotate_inverse, q, v)
    _both(S.projected_gravity, q)
    _both(lambda t: S.gait_clock(t, 0.8), rng.random(6) * 5.0)
    _both(lambda f: S.stack_transitions(f, 2), rng.normal(size=(9, 4)))
    boxes = np.array([[0.5, 0.0, 0.05, 0.2, 1.0, 0.05], [0.9, 0.0, 0.15, 0.2, 1.0, 0.05]])
    xy = rng.uniform(0.0, 1.2, size=(6, 2, 2))
    _same(terrain_height(boxes, xy), terrain_height(_t(boxes), _t(xy)))
    _same(terrain_height(np.zeros((0, 6)), xy), terrain_height(np.zeros((0, 6)), _t(xy)))


def test_observation_and_style_terms_agree_on_torch():
    rng = np.random.default_rng(2)
    n, j = 5, 31
    arrays = [rng.normal(size=(n, k)) for k in (3, 3, 3, j, j, j)]
    _both(lambda *xs: O.policy_observation(*xs), *arrays)
    _both(lambda t, *xs: O.policy_observation(*xs, clock=(t, 0.8)), rng.random(n), *arrays)
    style = [rng.random(n), *(rng.normal(size=(n, k)) for k in (3, 3, 3, j, j)),
             rng.normal(size=(n, 2, 3))]
    _both(lambda *xs: O.style_features(*xs), *style)


@pytest.fixture
def stepped(sim_model, retargeted, monkeypatch):
    """A JAXON env with a gait clock stepped under random actions; the (env, signals, terms)
    of its last step's reward loop."""
    robot, m = sim_model
    cfg = EnvConfig(num_envs=4, nthread=0, gait={"clock_period_s": 0.8},
                    rewards={"gait_contact": 0.5, "swing_height": -10.0, "feet_slip": -1.0})
    env = VecEnv(m, cfg, robot.stand_q(), load_reference(retargeted), seed=3)
    seen = {}

    def spy(e, sig):
        seen["sig"] = sig
        seen["terms"] = T.compute_terms(e, sig)
        seen["env"] = {k: np.copy(getattr(e, k)) for k in
                       ("command", "action", "last_action", "last_last_action", "qvel",
                        "last_dq", "steps")}
        return seen["terms"]

    monkeypatch.setattr("hmimic.sim.env.compute_terms", spy)
    env.reset()
    rng = np.random.default_rng(0)
    for _ in range(15):
        env.step(env.action + 0.05 * rng.normal(size=env.action.shape))
    return env, seen


def test_the_registered_reward_terms_agree_on_torch(stepped):
    """The registry's terms, run on a torch copy of one real step's env arrays and signals,
    give the NumPy terms of that step."""
    env, seen = stepped
    proxy = SimpleNamespace(cfg=env.cfg, dt=env.dt, n=env.n, terrain_boxes=env.terrain_boxes,
                            **{k: _t(v) for k, v in seen["env"].items()})
    sig = seen["sig"]
    sig_t = dataclasses.replace(sig, **{f.name: _t(getattr(sig, f.name))
                                        for f in dataclasses.fields(sig) if f.name != "fell_by"})
    terms_t = T.compute_terms(proxy, sig_t)
    assert list(terms_t) == list(seen["terms"])
    for k, v in seen["terms"].items():
        _same(v, terms_t[k])
    assert np.any(seen["terms"]["gait_contact"] > 0)  # the clock's terms were live
