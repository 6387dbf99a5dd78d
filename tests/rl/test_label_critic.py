"""A label-conditioned motion critic (`critic_condition: label`): the critic reads a one-hot of
the motion label beside each style transition (reference frames: their own label; policy
samples: the label their command was drawn for), so standing under a walk command is judged
against walking instead of passing for the stand references."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from pydantic import ValidationError

from hmimic.rl.algorithm import AmpPpo
from tests.rl.params import flat_config

STAND, WALK = 0, 1
REFERENCE_MODE = {"commands": {"mode": "reference"}}


class TwoLabels:
    """Reference transitions of one 2-d feature per frame: stand frames near 0, walk frames
    near 3 (every label equally likely)."""

    labels = ["stand", "walk"]

    def sample_labelled_transitions(self, rng: np.random.Generator, n: int, steps: int
                                    ) -> tuple[np.ndarray, np.ndarray]:
        lab = rng.integers(0, 2, size=n)
        x = rng.normal(3.0 * lab[:, None], 0.1, size=(n, 2 * (steps + 1)))
        return x, lab


def _alg(condition: str) -> AmpPpo:
    cfg = flat_config(actor_hidden=(8,), critic_hidden=(8,), motion_critic_hidden=(16, 16),
                      critic_batch=128, buffer_size=2048, critic_lr=1e-2, loss="wgan-sb",
                      critic_condition=condition, env=REFERENCE_MODE, gp_space="normalized")
    return AmpPpo(cfg, obs_dim=1, act_dim=1, num_envs=256, style_dim=2, reference=TwoLabels())


def test_the_label_travels_as_a_one_hot_before_the_transition():
    alg = _alg("label")
    assert alg.dim_x == 2 * 2 + 2 and alg.critic.norm.mean.shape[-1] == 6
    x = np.arange(12.0).reshape(3, 4)
    got = alg.conditioned(x, np.array([WALK, STAND, WALK]))
    np.testing.assert_array_equal(got[:, :2], [[0, 1], [1, 0], [0, 1]])
    np.testing.assert_array_equal(got[:, 2:], x)  # the newest frame stays last
    alg.style_reward(x, np.array([WALK, STAND, WALK]))
    np.testing.assert_array_equal(alg.buffer.latest(3).numpy(), got)  # what the critic trains on
    with pytest.raises(ValueError, match="label"):
        alg.style_reward(x)
    plain = _alg("none")  # unconditioned: the labels are ignored, the input is x
    assert plain.dim_x == 4
    np.testing.assert_array_equal(plain.conditioned(x, np.array([0, 1, 0])), x)


def test_standing_under_a_walk_command_passes_only_for_an_unconditioned_critic():
    """Policy samples that stand (features of the stand references) while commanded to walk:
    an unconditioned critic cannot tell them from the stand references (AUC near 0.5), the
    label-conditioned one ranks the stand references above them."""
    rng = np.random.default_rng(0)
    auc = {}
    for condition in ("none", "label"):
        torch.manual_seed(0)
        alg = _alg(condition)
        for _ in range(8):
            alg.style_reward(rng.normal(0.0, 0.1, size=(256, 4)), np.full(256, WALK))
        for _ in range(40):
            alg._update_critic()
        ref = alg.conditioned(rng.normal(0.0, 0.1, size=(512, 4)), np.full(512, STAND))
        gen = alg.buffer.latest(512)
        with torch.no_grad():
            d_ref, d_gen = alg.critic(alg.t(ref)), alg.critic(gen)
        auc[condition] = float((d_ref[:, None] > d_gen[None]).float().mean())
    assert abs(auc["none"] - 0.5) < 0.15, auc
    assert auc["label"] > 0.95, auc


def test_a_label_conditioned_critic_needs_commands_drawn_per_label():
    with pytest.raises(ValidationError, match="commands.mode: reference"):
        flat_config(critic_condition="label")
    flat_config(critic_condition="label", env=REFERENCE_MODE)


def test_each_environment_knows_the_label_its_command_was_drawn_for(retargeted):
    """env.command_label follows every draw (resets and the periodic resampling): stand
    commands are zero, the others lie in their label's measured speed range."""
    from hmimic.rl.config import nest_flat
    from hmimic.stages._sim import build_runner
    from hmimic.stages.train import resolve_config

    cfg = resolve_config("demo", None, {}, nest_flat({
        "steps_per_env": 4, "actor_hidden": [16], "critic_hidden": [16],
        "motion_critic_hidden": [8], "critic_batch": 8, "buffer_size": 1000,
        "critic_condition": "label",
        "env": {"num_envs": 32, "commands": {"mode": "reference", "resample_s": 0.1}}}))
    runner = build_runner(cfg, None, retargeted)
    env, ref = runner.env, runner.ref
    assert runner.alg.n_cond == len(ref.labels) >= 2
    seen = set()
    for _ in range(20):
        names = np.array(ref.labels)[env.command_label]
        assert np.all(env.command[names == "stand"] == 0.0)
        for lbl in set(names) - {"stand"}:
            lo, hi = ref.label_speed_range(lbl)
            vx = env.command[names == lbl, 0]
            assert np.all((vx >= lo - 1e-9) & (vx <= min(hi, cfg.env.commands.lin_vel_x[1])))
        seen |= set(zip(range(env.n), env.command_label.tolist(), strict=True))
        env.step(np.tile(runner.stand_q, (env.n, 1)))
    assert len(seen) > env.n  # labels were drawn anew while the episodes went on


def test_velocity_error_is_logged_per_commanded_label(retargeted):
    """vel_x_abs_err/<label>: the commanded-minus-measured forward speed over the steps that
    obeyed a command of that label; their step-weighted mean is the overall error."""
    from hmimic.rl.config import nest_flat
    from hmimic.stages._sim import build_runner
    from hmimic.stages.train import resolve_config

    cfg = resolve_config("demo", None, {}, nest_flat({
        "steps_per_env": 4, "actor_hidden": [16], "critic_hidden": [16],
        "motion_critic_hidden": [8], "critic_batch": 8, "buffer_size": 1000,
        "env": {"num_envs": 16, "commands": {"mode": "reference"}}}))
    runner = build_runner(cfg, None, retargeted)
    m = runner.train_iteration()
    per = {k.split("/")[1]: v for k, v in m.items() if k.startswith("vel_x_abs_err/")}
    assert set(per) <= set(runner.env.commands.labels) and per
    assert all(v >= 0 for v in per.values())
    assert not [k for k in m if "_err_" in k or "_n_" in k]  # the sums stay internal
