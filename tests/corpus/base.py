"""The valid inputs the malformed corpus (tests/corpus/cases.py) is derived from, made at test
time from the real data (nothing of ../shared/data is copied into the repository): the walk
clip, JAXON's URDF and G1's MJCF, binding artifacts for both robots, a small dataset (index and
clips, JAXON), and the committed JAXON run (models/jaxon-stand)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
COMMITTED_RUN = ROOT / "models/jaxon-stand"


@dataclass(frozen=True)
class Base:
    walk: Path  # a real BVH clip (CMU walk)
    urdf: Path  # JAXON's URDF
    g1_xml: Path  # G1's MJCF
    g1_spec: str  # the bundled G1 spec YAML text
    binding: Path  # a valid JAXON binding artifact of the walk
    binding_g1: Path  # the same for G1
    index: Path  # a valid dataset index (JAXON, 50 Hz): one motion clip, one stand clip
    clip: Path  # its motion clip
    run: Path  # the committed JAXON run (checkpoint.pt, config.json)
    state: dict[str, Any]  # the committed checkpoint's contents
    g1_record: dict[str, Any]  # robot record of G1 (what artifacts store about their robot)


def _dataset(out: Path, urdf: Path) -> tuple[Path, Path]:
    """Two synthesised clips of JAXON holding its stand pose (retarget's own writer), indexed
    as a walk and a stand: valid input for `train` up to the simulator."""
    from hmimic.retarget.config import RetargetConfig
    from hmimic.stages._robot import load_model, resolve_robot, robot_record
    from hmimic.stages.retarget import retarget_stand

    robot = resolve_robot(urdf)
    cfg = RetargetConfig(filmstrip=False)
    clips = []
    for name in ("walk", "stand"):
        rep = retarget_stand(robot, out / f"{name}.parquet", cfg, 1.0)
        clips.append({"clip": f"{name}.parquet", "label": name, "frames": rep["frames"],
                      "speed_range_m_s": [0.0, 0.0], "flagged": False})
    index = {"schema": {"name": "hmimic.dataset_index", "version": 2}, "meta": {},
             "clips": clips, "label_probabilities": {"walk": 0.8, "stand": 0.2},
             "dropped_labels": [], "robot": robot_record(load_model(robot))}
    (out / "index.json").write_text(json.dumps(index, indent=1))
    return out / "index.json", out / "walk.parquet"


def make_base(out: Path, data_dir: Path, urdf: Path, walk: Path) -> Base:
    import torch

    from hmimic.io.package_data import package_text
    from hmimic.stages._robot import load_model, resolve_robot, robot_record
    from hmimic.stages.bind import BindConfig, run_bind

    b = run_bind(walk, resolve_robot(urdf), out / "walk.binding.json",
                 BindConfig(plot=False)).output
    b_g1 = run_bind(walk, resolve_robot("g1"), out / "walk_g1.binding.json",
                    BindConfig(plot=False)).output
    (out / "dataset").mkdir()
    index, clip = _dataset(out / "dataset", urdf)
    state = torch.load(COMMITTED_RUN / "checkpoint.pt", map_location="cpu", weights_only=False)
    return Base(walk=walk, urdf=urdf, g1_xml=data_dir / "robots/unitree_g1/g1.xml",
                g1_spec=package_text("robots/g1.yaml"), binding=b, binding_g1=b_g1,
                index=index, clip=clip, run=COMMITTED_RUN, state=state,
                g1_record=robot_record(load_model(resolve_robot("g1"))))
