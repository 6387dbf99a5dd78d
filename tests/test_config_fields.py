"""Every field of every typed config is read somewhere (no dead settings): a static check that
each field name appears as an attribute access (`cfg.field`) in the package outside the class
that declares it, or is on the short list of fields read through a mapping, with the reader."""

from __future__ import annotations

import ast
from pathlib import Path

from pydantic import BaseModel

from hmimic.eval.config import EvaluateConfig
from hmimic.retarget.config import RetargetConfig
from hmimic.rl.config import TrainConfig
from hmimic.robot.spec import RobotSpec
from hmimic.stages.bind import BindConfig

ROOT = Path(__file__).resolve().parents[1] / "hmimic"
#: fields read by key from a dumped mapping, and where (checked to contain the key)
from hmimic.sim.reward_terms import weight_names  # noqa: E402

READ_BY_KEY = {("RobotSpec", "actuated_joints"): "robot/model.py"}


def _models(cls: type[BaseModel], seen: dict[str, type[BaseModel]]) -> None:
    seen[cls.__name__] = cls
    for f in cls.model_fields.values():
        for t in (f.annotation, *getattr(f.annotation, "__args__", ())):
            for u in (t, *getattr(t, "__args__", ())):
                if isinstance(u, type) and issubclass(u, BaseModel) and u.__name__ not in seen:
                    _models(u, seen)


def _attribute_reads() -> set[str]:
    names: set[str] = set()
    for p in ROOT.rglob("*.py"):
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Load):
                names.add(node.attr)
    return names


def test_every_config_field_is_read():
    models: dict[str, type[BaseModel]] = {}
    for cls in (TrainConfig, RetargetConfig, BindConfig, RobotSpec, EvaluateConfig):
        _models(cls, models)
    reads = _attribute_reads()
    dead = []
    for name, cls in models.items():
        for field in cls.model_fields:
            where = READ_BY_KEY.get((name, field))
            if name == "RewardConfig" and field in weight_names():
                continue  # a term's weight, read by name (hmimic.sim.reward_terms)
            if where:
                assert field in (ROOT / where).read_text()
            elif field not in reads:
                dead.append(f"{name}.{field}")
    assert not dead, f"config fields read nowhere: {dead}"
    assert {"TrainConfig", "EnvConfig", "SimConfig", "RewardConfig", "RobotSpec",
            "ActuatorGroup"} <= set(models)


def test_every_shipped_training_config_resolves():
    """pipelines/configs/*.yaml are what the Makefile and the READMEs tell users to run: each
    must resolve to a TrainConfig (a renamed or mistyped field fails here, not hours later)."""
    from hmimic.stages.train import resolve_config

    configs = sorted((ROOT.parent / "pipelines" / "configs").rglob("*.yaml"))
    assert len([p for p in configs if p.parent.name == "ablations"]) >= 20
    for path in configs:
        cfg = resolve_config("demo", path, {}, None)
        assert cfg.model_dump(mode="json")  # resolved, fully typed


def test_the_makefile_names_config_files_not_set_strings():
    """Experiment variants are YAML files (`extends:` a base); the Makefile passes only the
    G1 thread counts with --set (a property of the machine, not of the experiment), and the
    all-gaits lineage's resume overrides (ALL_GAITS_SET, empty by default)."""
    text = (ROOT.parent / "Makefile").read_text()
    sets = [line for line in text.splitlines() if "--set" in line and not line.startswith("#")]
    # ALL_GAITS_SET: a resumed segment's overrides (recorded in the run's `resumed_with`)
    assert all("checkpoint_every" in s or "threads" in s or "device=" in s or
               "stand_episodes" in s or "push_speeds" in s or "$(ALL_GAITS_SET)" in s
               for s in sets), sets
    for arm in ("arms", "control", "label-standardised"):
        assert (ROOT.parent / f"pipelines/configs/ablations/{arm}.yaml").is_file()
