"""One nested training config (runner, policy, ppo, critic, env) with one set of defaults: the
update and the motion critic read their sections themselves (no re-packing), stored flat
configs from before the nesting load into the same values, and a flat name in a user's
config file or --set is refused with the section it moved to."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hmimic.errors import ConfigError
from hmimic.rl.algorithm import AmpPpo
from hmimic.rl.config import (
    FLAT_FIELDS,
    SECTIONS,
    CriticConfig,
    PolicyConfig,
    PpoConfig,
    RunnerConfig,
    TrainConfig,
    train_config_from_dict,
)
from hmimic.stages.train import resolve_config

ROOT = Path(__file__).resolve().parents[2]


def _section_fields() -> list[tuple[str, str]]:
    return [(s, n) for s in SECTIONS
            for n in TrainConfig.model_fields[s].annotation.model_fields]


def test_the_update_and_the_critic_read_their_own_sections():
    cfg = TrainConfig(ppo=PpoConfig(clip=0.1, epochs=7), critic=CriticConfig(loss="bce", eta=0.4),
                      policy=PolicyConfig(actor_hidden=(8,), critic_hidden=(8,)),
                      runner=RunnerConfig(steps_per_env=4))
    alg = AmpPpo(cfg, obs_dim=3, act_dim=2, num_envs=2)
    assert alg.ppo is cfg.ppo and alg.cp is cfg.critic  # the sections themselves
    assert (alg.ppo.clip, alg.ppo.epochs, alg.cp.loss, alg.cp.eta) == (0.1, 7, "bce", 0.4)


def test_every_flat_field_has_one_home():
    homes = list(FLAT_FIELDS.values())
    assert len(homes) == len(set(homes))
    assert set(homes) <= set(_section_fields())
    assert set(_section_fields()) - set(homes) == {("critic", "bce_reward_clip")}


def test_a_flat_stored_config_loads_into_the_same_values():
    """models/jaxon-all-gaits's stored config as written at stop 44, before the nesting
    (flat; tests/data): every field arrives in its section with its value."""
    stored = json.loads((ROOT / "tests/data/flat_train_config_stop44.json").read_text())
    cfg = train_config_from_dict(stored).model_dump(mode="json")
    moved = [k for k in stored if k in FLAT_FIELDS]
    assert len(moved) == len(stored) - 1  # all but env
    for k in moved:
        sec, name = FLAT_FIELDS[k]
        assert cfg[sec][name] == stored[k], k


def test_a_flat_name_from_the_user_names_its_section():
    with pytest.raises(ConfigError, match="'min_action_std': now 'policy.min_action_std'"):
        resolve_config("demo", None, {}, {"min_action_std": 0.1})
    cfg = resolve_config("demo", None, {}, {"policy": {"min_action_std": 0.1}})
    assert cfg.policy.min_action_std == 0.1 and cfg.runner.compile  # the demo preset


def test_the_config_files_are_nested():
    """Every training YAML under pipelines/configs names its fields inside sections."""
    import yaml

    files = sorted((ROOT / "pipelines/configs").rglob("*.yaml"))
    assert files
    for f in files:
        top = set(yaml.safe_load(f.read_text()) or {})
        assert not top & set(FLAT_FIELDS), (f.name, top & set(FLAT_FIELDS))
