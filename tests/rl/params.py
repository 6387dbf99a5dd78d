"""Test shorthand: a TrainConfig from field names of its sections (each name lives in exactly
one section, hmimic.rl.config.FLAT_FIELDS, so `flat_config(epochs=2, loss="bce")` means
`TrainConfig(ppo={"epochs": 2}, critic={"loss": "bce"})`), and the update's sections of one."""

from __future__ import annotations

from typing import Any

from hmimic.rl.config import CriticConfig, PpoConfig, TrainConfig, nest_flat


def flat_config(**fields: Any) -> TrainConfig:
    return TrainConfig.model_validate(nest_flat(fields))


def critic_params(**fields: Any) -> CriticConfig:
    return flat_config(**fields).critic


def ppo_params(**fields: Any) -> PpoConfig:
    return flat_config(**fields).ppo
