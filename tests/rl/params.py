"""The update's settings from a TrainConfig with a few fields set (the one set of defaults)."""

from __future__ import annotations

from hmimic.rl.config import TrainConfig
from hmimic.rl.critic import CriticParams
from hmimic.rl.ppo import PpoParams


def critic_params(**fields) -> CriticParams:
    return CriticParams.of(TrainConfig(**fields))


def ppo_params(**fields) -> PpoParams:
    return PpoParams.of(TrainConfig(**fields))
