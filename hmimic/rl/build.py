"""Building the trainer from parts already loaded (no files: hmimic.stages reads the model,
the clips and the checkpoints and hands their arrays here): the env of a robot, the reference
with its mirror images, the action map, the symmetry maps and the runner; and what a
checkpoint's state needs before it loads into a runner built with today's settings."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from hmimic.errors import ConfigError
from hmimic.rl.actions import action_scale_q
from hmimic.rl.config import TrainConfig
from hmimic.rl.distributed import Comm, rank_seed
from hmimic.rl.networks import widen_first_layer
from hmimic.rl.runner import Runner
from hmimic.rl.symmetry import MirrorMaps
from hmimic.robot.model import RobotModel
from hmimic.sim.actuators import pd_gains
from hmimic.sim.env import VecEnv
from hmimic.sim.env_config import EnvConfig, GaitConfig
from hmimic.sim.mirror import mirror_clip, mirror_map, observation_mirror
from hmimic.sim.obs_terms import policy_spec
from hmimic.sim.reference import ReferenceMotions


def make_env(cfg: EnvConfig, robot: RobotModel, model: mujoco.MjModel,
             reference: ReferenceMotions | None, seed: int) -> VecEnv:
    """The vectorised env of a robot (termination height from its spec)."""
    return VecEnv(model, cfg, robot.stand_q(), reference, seed,
                  termination_height_m=robot.config.termination_height_m)


def with_mirrored(ref: ReferenceMotions, model: mujoco.MjModel) -> ReferenceMotions:
    """The same reference plus a left-right mirrored copy of every clip (the joint map from
    the model's geometry, hmimic.sim.mirror)."""
    perm, sign = mirror_map(model)
    return ref.extended([mirror_clip(c, perm, sign) for c in ref.clips])


def symmetry_maps(model: mujoco.MjModel, env: VecEnv, offset_q: np.ndarray,
                  scale_q: np.ndarray, device: str) -> MirrorMaps:
    """The left-right maps of the env's observations and the policy's actions."""
    try:
        perm, sign = mirror_map(model)
        obs_index, obs_sign = observation_mirror(env.obs_spec, perm, sign)
    except ValueError as e:
        raise ConfigError(f"train config: symmetry_loss: {e}") from None
    return MirrorMaps.build(obs_index, obs_sign, perm, sign, offset_q, scale_q, device)


def assemble_runner(cfg: TrainConfig, rm: RobotModel, model: mujoco.MjModel,
                    reference: ReferenceMotions, comm: Comm | None = None) -> Runner:
    """The envs (this rank's seed), the action map and the trainer of a loaded robot and its
    reference motions (mirrored here when the config says so)."""
    if cfg.env.reference.mirror:
        reference = with_mirrored(reference, model)
    env = make_env(cfg.env, rm, model, reference,
                   rank_seed(cfg.runner.seed, comm.rank if comm is not None else 0))
    offset = reference.mean_joint_positions() \
        if cfg.policy.action_offset == "reference_mean" else None
    try:
        scale = action_scale_q(cfg.policy.action_scale_by, cfg.policy.action_scale,
                               pd_gains(model)[0], model.actuator_forcerange[:, 1])
    except ValueError as e:
        raise ConfigError(f"train config: {e}") from None
    mirror = symmetry_maps(model, env, rm.stand_q() if offset is None else offset, scale,
                           cfg.runner.device) if cfg.ppo.symmetry_loss > 0 else None
    return Runner(env, reference, cfg, rm.stand_q(), offset, scale, mirror, comm)


def adopt_narrower_critic(runner: Runner, s: dict[str, Any]) -> None:
    """A checkpoint whose value function saw only the observation, loaded into a privileged
    critic: its first layer gets zero columns for the new inputs (the same function), and
    Adam's moments for that weight get zero columns too."""
    ac = runner.alg.ac
    key = "critic.0.weight"
    names = [n for n, _ in ac.named_parameters()]
    in_dim = int(ac.state_dict()[key].shape[1])
    if not widen_first_layer(s["ac"], key, in_dim):
        return
    moments = s["opt"]["state"].get(names.index(key), {})
    for m in ("exp_avg", "exp_avg_sq"):
        if m in moments:
            widen_first_layer(moments, m, in_dim)


def checkpoint_observation_size(state: dict[str, Any], num_joints: int) -> int:
    """The observation a checkpoint's policy takes, by its own config (its observation terms
    and gait clock; both absent in checkpoints older than them: the paper's layout)."""
    env = (state.get("config") or {}).get("env") or {}
    gait = GaitConfig.model_validate(env.get("gait") or {})
    return policy_spec(num_joints, gait.nominal_period_s, env.get("observations")).size
