"""The update's settings have one set of defaults, TrainConfig's: PpoParams and CriticParams
declare none for a field they take from the config, so a run's stored config says it all."""

from __future__ import annotations

import dataclasses

from hmimic.rl.config import TrainConfig
from hmimic.rl.critic import CriticParams
from hmimic.rl.ppo import PpoParams

FIXED = {"value_coef", "max_grad_norm", "lr_max", "bce_reward_clip"}  # not config fields


def test_no_second_set_of_defaults():
    for cls in (PpoParams, CriticParams):
        for f in dataclasses.fields(cls):
            has_default = f.default is not dataclasses.MISSING
            assert has_default == (f.name in FIXED), f"{cls.__name__}.{f.name}"


def test_built_from_the_config_field_by_field():
    cfg = TrainConfig(clip=0.1, epochs=7, entropy_coef=0.003, value_clip=0.5, lr_min=2e-5,
                      symmetry_loss=0.2, loss="bce", eta=0.4, gp_weight=3.0,
                      style_max_logit=4.0, gp_space="normalized")
    p, c = PpoParams.of(cfg), CriticParams.of(cfg)
    assert (p.clip, p.epochs, p.entropy_coef, p.value_clip, p.lr_min, p.symmetry_coef) == (
        0.1, 7, 0.003, 0.5, 2e-5, 0.2)
    assert (p.minibatches, p.desired_kl, p.kl_per) == (4, 0.01, "minibatch")
    assert (c.loss, c.eta, c.gp_weight, c.max_logit, c.gp_space) == (
        "bce", 0.4, 3.0, 4.0, "normalized")
    assert (c.centered_reward, c.center) == (False, "reference")
