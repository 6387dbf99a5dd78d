"""Shared by the stages (not a stage): the simulated robot and reference motions read from
files: the compiled MuJoCo model of a robot, retargeted clips as arrays, a dataset index."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from hmimic.errors import ConfigError, HmimicError
from hmimic.io.artifacts import atomic_path
from hmimic.io.robot_files import read_hulls, read_vrml_model, urdf_without_geometry
from hmimic.rl.build import assemble_runner
from hmimic.rl.config import TrainConfig
from hmimic.rl.distributed import Comm
from hmimic.rl.runner import Runner
from hmimic.robot.model import RobotModel
from hmimic.robot.spec import ResolvedRobot, RobotSpec
from hmimic.sim.config import SimConfig
from hmimic.sim.env_config import EnvConfig, ReferenceConfig
from hmimic.sim.model import build_spec, to_mjcf
from hmimic.sim.model_mjcf import build_mjcf_spec
from hmimic.sim.reference import ClipArrays, ReferenceMotions
from hmimic.sim.straighten import straighten_clip
from hmimic.sim.terrain import add_rough, add_stairs
from hmimic.stages._index import read_index, read_reference_clip
from hmimic.stages._robot import load_model, recorded_spec, robot_from_record


def robot_sibling(model_file: str | Path, relative_in_data: str | None) -> Path | None:
    """A file of the robot spec (VRML, hulls) next to the given model file, if it exists."""
    if relative_in_data is None:
        return None
    candidate = Path(model_file).parent / Path(relative_in_data).name
    return candidate if candidate.exists() else None


def load_sim(robot: ResolvedRobot, sim: SimConfig, terrain: str = "flat",
             stair_height_m: float = 0.05, seed: int = 0
             ) -> tuple[RobotModel, mujoco.MjModel, str]:
    """Robot description, compiled MuJoCo model and its MJCF text: the robot's model spec
    (from its MJCF, or from its URDF with the VRML's rotor figures and the convex hulls), the
    terrain added, the MJCF text compiled."""
    model_robot = load_model(robot)
    spec_cfg, path = robot.spec, robot.model_path
    if spec_cfg.model_format == "mjcf":
        spec = build_mjcf_spec(path, spec_cfg, model_robot.actuated_joints, sim)
    else:
        vrml_path = robot_sibling(path, spec_cfg.vrml)
        hulls = read_hulls(robot_sibling(path, spec_cfg.hull_dir),
                           [f.name for f in model_robot.full.frames])
        spec = build_spec(urdf_without_geometry(path), spec_cfg, sim,
                          read_vrml_model(vrml_path) if vrml_path else None, hulls)
    if terrain == "stairs":
        add_stairs(spec, step_height_m=stair_height_m)
    elif terrain != "flat":
        add_rough(spec, np.random.default_rng(seed))
    xml = to_mjcf(spec, spec_cfg)
    return model_robot, mujoco.MjModel.from_xml_string(xml), xml


def sole_names(spec: RobotSpec) -> tuple[str, str]:
    """The spec's sole frames (left, right): the clip columns of the feet."""
    feet = spec.feet
    if feet is None:
        raise ConfigError(f"robot {spec.name!r}: the spec names no feet (`feet:` with the soles)")
    return feet.left.sole, feet.right.sole


def clip_arrays(path: Path, label: str = "unlabelled",
                soles: tuple[str, str] = ("L_SOLE", "R_SOLE")) -> ClipArrays:
    return read_reference_clip(path, label, soles)


def index_robot(index_path: Path) -> ResolvedRobot:
    """The robot a dataset index was retargeted to."""
    robot = robot_from_record(read_index(index_path)["robot"], str(index_path))
    assert robot is not None  # read_index refuses an index without its robot
    return robot


def load_reference(index_path: Path, cfg: ReferenceConfig | None = None,
                   rate_hz: float | None = None,
                   style_names: tuple[str, ...] | None = None) -> ReferenceMotions:
    """All clips of a dataset index (retarget output) as reference motions, sampled as `cfg`
    says (None: by clip with the index's label mix, as runs before issue 12; `straighten`:
    each clip's mean turn taken out); every clip must be at `rate_hz` where given (an error
    names the clip's file); `style_names`: the style terms the critic reads (env.style_features;
    None: the paper's)."""
    index = read_index(index_path)
    spec = recorded_spec(index["robot"], str(index_path))
    assert spec is not None  # read_index refuses an index without its robot
    soles, joints = sole_names(spec), spec.actuated_joints
    clips = [read_reference_clip(index_path.parent / c["clip"], c["label"], soles, joints,
                                 rate_hz) for c in index["clips"]]
    if not clips:
        raise HmimicError(f"{index_path}: the dataset index lists no clips")
    if all(c.label == "stand" for c in clips):
        raise HmimicError(f"{index_path}: the dataset index holds no motion clip (stand only); "
                          "retarget walks or runs (--keep-flagged keeps flagged ones)")
    if cfg is None:
        return ReferenceMotions(clips, index["label_probabilities"], style_names=style_names)
    if cfg.straighten:
        clips = [straighten_clip(c) for c in clips]
    probs = cfg.label_probabilities or index["label_probabilities"]
    unknown = sorted(set(probs) - {c.label for c in clips} - {"stand"})
    if cfg.label_probabilities and unknown:
        raise HmimicError(f"env.reference.label_probabilities: {index_path} has no clip "
                          f"labelled {', '.join(unknown)}")
    return ReferenceMotions(clips, probs, cfg.sampling, cfg.stand_speed_m_s, style_names)


def write_video(path: Path, frames: list, fps: int) -> None:
    try:
        import imageio.v2 as imageio
    except ImportError:
        raise HmimicError("writing MP4 needs imageio[ffmpeg]: pip install 'hmimic[video]'") \
            from None
    with atomic_path(path, keep_suffix=True) as tmp:
        with imageio.get_writer(tmp, format="FFMPEG", fps=fps, codec="libx264",
                                macro_block_size=8) as w:
            for f in frames:
                w.append_data(f)  # type: ignore[attr-defined]


def build_runner(cfg: TrainConfig, robot: ResolvedRobot | None,
                 index: Path, comm: Comm | None = None) -> Runner:
    """The simulated robot (None: the index's) and the reference motions of `index` read,
    then the envs and the trainer built (hmimic.rl.build); with a distributed `comm`, this
    rank's envs (its own seed)."""
    reference = load_reference(index, cfg.env.reference, policy_rate_hz(cfg.env),
                               cfg.env.style_features)
    rm, model, _ = load_sim(robot or index_robot(index), cfg.env.sim, terrain=cfg.env.terrain,
                            stair_height_m=cfg.env.stair_height_m, seed=cfg.runner.seed)
    return assemble_runner(cfg, rm, model, reference, comm)


def policy_rate_hz(env: EnvConfig) -> float:
    return 1.0 / (env.sim.timestep_s * env.sim.substeps)
