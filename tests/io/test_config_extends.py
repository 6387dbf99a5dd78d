"""A config file that extends another: the base read first, the variant merged over it key by
key (nested mappings too, lists replaced whole), chains of three, and one-line errors for a
missing base, a base that is not a path and a cycle."""
from __future__ import annotations

from pathlib import Path

import pytest

from hmimic.errors import ConfigError
from hmimic.rl.config import TrainConfig
from hmimic.stages._config import read_config_file, resolve


def _write(d: Path, name: str, text: str) -> Path:
    (d / name).write_text(text)
    return d / name


def test_a_chain_merges_key_by_key(tmp_path: Path) -> None:
    _write(tmp_path, "a.yaml", "policy: {init_std: 0.2}\nenv:\n  num_envs: 64\n  nthread: 1\n"
           "  commands:\n    yaw_rate: [-0.3, 0.3]\n")
    (tmp_path / "sub").mkdir()
    _write(tmp_path / "sub", "b.yaml", "extends: ../a.yaml\nenv:\n  num_envs: 128\n")
    c = _write(tmp_path, "c.yaml", "extends: sub/b.yaml\npolicy: {init_std: 0.6}\n"
               "env:\n  commands:\n    yaw_rate: [0.0, 0.0]\n")
    assert read_config_file(c) == {"policy": {"init_std": 0.6}, "env": {
        "num_envs": 128, "nthread": 1, "commands": {"yaw_rate": [0.0, 0.0]}}}
    cfg = resolve(TrainConfig, config_file=c)
    assert (cfg.policy.init_std, cfg.env.num_envs, cfg.env.nthread) == (0.6, 128, 1)


@pytest.mark.parametrize("text,msg", [
    ("extends: nowhere.yaml\n", r"v.yaml: field 'extends': .*nowhere.yaml not found"),
    ("extends: [a.yaml]\n", r"v.yaml: field 'extends': expected the path of a config file"),
    ("extends: v.yaml\n", r"v.yaml: field 'extends': v.yaml extends this file again"),
])
def test_bad_extends_name_the_file_and_field(tmp_path: Path, text: str, msg: str) -> None:
    with pytest.raises(ConfigError, match=msg):
        read_config_file(_write(tmp_path, "v.yaml", text))


def test_a_longer_cycle_is_found(tmp_path: Path) -> None:
    _write(tmp_path, "x.yaml", "extends: y.yaml\n")
    _write(tmp_path, "y.yaml", "extends: x.yaml\n")
    with pytest.raises(ConfigError, match=r"y.yaml: field 'extends': x.yaml extends this"):
        read_config_file(tmp_path / "x.yaml")


def test_a_shipped_variant_is_its_base_with_its_change() -> None:
    from hmimic.stages.train import resolve_config

    d = Path(__file__).resolve().parents[2] / "pipelines" / "configs"
    wide = resolve_config("demo", d / "g1-walk-push-gait-wide.yaml", {}, None).model_dump()
    base = resolve_config("demo", d / "g1-walk-push-gait.yaml", {}, None).model_dump()
    assert (wide["policy"].pop("init_std"), base["policy"].pop("init_std")) == (0.6, 0.2)
    assert wide == base
