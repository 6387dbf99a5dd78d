"""Typed training configuration, nested as rsl_rl's: `runner` (seeds, devices, rollout length,
checkpoints), `policy` (the actor-critic networks and the action space), `ppo` (the update),
`critic` (the motion critic: its loss, input and reward), `env`. One set of defaults, these;
the update and the critic read their sections directly. `paper` is HumanMimic's network and
learning-rate setting; the default is a smaller, faster one for this 2-core CPU. Stored
configs from before the nesting (flat fields) are moved into their sections on load."""

from __future__ import annotations

import copy
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from hmimic.errors import check_known
from hmimic.rl.critic import LOSSES
from hmimic.sim.commands import COMMAND_TERMS
from hmimic.sim.env_config import CommandConfig, EnvConfig, RandomizationConfig


class _Section(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class RunnerConfig(_Section):
    """Seeds, devices and threads, the rollout length, checkpoints."""
    seed: int = 0
    device: str = "cpu"
    torch_threads: int = Field(2, ge=1, description="intra-op threads of the updates")
    compile: bool = Field(False, description=(
        "torch.compile the PPO loss (a C++ compiler; about 30 s once, then the update is about "
        "20 % faster; without a compiler it runs uncompiled and says so)"))
    inference_threads: int = Field(
        1, ge=1, description="torch threads while MuJoCo steps (it has its own pool)")
    iterations: int = Field(200, ge=1, description="`hmimic train` without --iterations")
    steps_per_env: int = Field(24, ge=1, description="rollout length per iteration")
    checkpoint_every: int = Field(25, ge=1)


class PolicyConfig(_Section):
    """The actor-critic networks (the policy and its value function) and the action space."""
    actor_hidden: tuple[int, ...] = (256, 128, 64)
    critic_hidden: tuple[int, ...] = (256, 128, 64)
    privileged_critic: bool = Field(True, description=(
        "the value function also sees the 78-d style features of the state (base height and "
        "linear velocity, feet): an asymmetric actor-critic; the policy's input is unchanged"))
    init_std: float = Field(0.5, gt=0, description="initial action std (scaled units)")
    init: Literal["default", "orthogonal"] = Field("orthogonal", description=(
        "network initialisation: torch's default or orthogonal (gain sqrt 2, outputs 0.01/1)"))
    action_scale: float = Field(0.25, gt=0, description="target = offset + scale * a [rad]")
    action_scale_by: Literal["uniform", "effort"] = Field("uniform", description=(
        "per-joint scale: uniform (action_scale rad on every joint) or effort (action_scale x "
        "effort limit / kp: the same fraction of each joint's torque limit, hmimic.rl.actions)"))
    action_offset: Literal["stand", "reference_mean"] = Field("stand", description=(
        "the pose a = 0 stands for: the robot's stand pose, or the mean joint positions of the "
        "reference frames (label-weighted, as the critic sees them; stored in the checkpoint)"))
    min_action_std: float | None = Field(None, gt=0, description=(
        "a floor on the actor's action std (action units) on every joint, held after every "
        "update, so that exploration does not die out (without an entropy bonus the learned "
        "std keeps shrinking); None: learned freely; may be set on a resume (--set)"))
    warm_start_std: float | None = Field(None, gt=0, description=(
        "train --init-from: raise the actor's action std to at least this on every joint "
        "(action units), so a policy whose noise has shrunk explores again; None: keep the "
        "source's std"))


class PpoConfig(_Section):
    """The PPO update (hmimic.rl.ppo)."""
    learning_rate: float = Field(5e-4, gt=0)
    value_learning_rate: float | None = Field(None, gt=0, description=(
        "a fixed Adam rate of the value function; None: it shares the policy's KL-adaptive "
        "rate (rsl_rl). With a small action std the KL rule holds the policy's rate at "
        "lr_min, which then also slows the value function"))
    gamma: float = 0.99
    lam: float = 0.95
    clip: float = 0.2
    epochs: int = 4
    minibatches: int = 4
    entropy_coef: float = 0.0
    desired_kl: float | None = 0.01
    lr_min: float = Field(1e-5, gt=0, description="floor of the KL-adaptive learning rate")
    kl_per: Literal["minibatch", "epoch"] = Field("minibatch", description=(
        "the KL-adaptive rate steps on each minibatch's KL (rsl_rl) or on each epoch's mean"))
    value_clip: float | None = Field(None, description=(
        "max change of a value prediction per update, in return units; None: unclipped"))
    normalize_returns: bool = Field(True, description=(
        "scale rewards by the running std of the discounted return (as SB3's VecNormalize)"))
    timeout_bootstrap: Literal["current", "final"] = Field("final", description=(
        "a time-out bootstraps with gamma V of the current observation or of the final one"))
    symmetry_loss: float = Field(0.0, ge=0, description=(
        "weight of the actor's left-right symmetry loss, mean ||pi(mirrored s) - mirrored "
        "pi(s)||^2 in action units (hmimic.rl.symmetry); 0: off"))
    value_coef: float = Field(1.0, ge=0, description="weight of the value loss")
    max_grad_norm: float = Field(1.0, gt=0, description="gradient clipping (global norm)")
    lr_max: float = Field(1e-2, gt=0, description="ceiling of the KL-adaptive learning rate")


class CriticConfig(_Section):
    """The motion critic (hmimic.rl.critic): its loss, network, input, replay and reward."""
    loss: str = Field("wgan-sb", description=(
        "the motion critic's loss, a name of hmimic.rl.critic.LOSSES (bce, lsgan, wgan, "
        "wgan-sb)"))
    hidden: tuple[int, ...] = (256, 128)
    lr: float = Field(1e-4, gt=0)
    updates: int = Field(2, ge=0, description="critic minibatches per iteration")
    batch: int = Field(512, ge=8)
    buffer_size: int = Field(100_000, ge=1000)
    history: int = Field(1, ge=1, description="N: the critic sees N + 1 features")
    condition: Literal["none", "label"] = Field("none", description=(
        "what the motion critic sees besides the style transition: nothing (the paper), or "
        "a one-hot of the motion label (reference frames: their own; policy samples: the "
        "label their command was drawn for), so standing under a walk command is judged "
        "against walking; needs env.commands.mode: reference"))
    eta: float = 0.3
    gp_weight: float = 10.0
    max_logit: float = Field(10.0, description="r^S = exp(min(D, this)) (Wasserstein)")
    gp_space: Literal["raw", "normalized"] = Field("raw", description=(
        "the gradient penalty acts on raw style features (the paper's x^) or on the "
        "normalised ones the critic's network sees (AMP implementations)"))
    centered_reward: bool = Field(False, description=(
        "r^S = exp(D - c) instead of exp(D), c a running mean of D (see center)"))
    center: Literal["reference", "policy"] = Field("reference", description=(
        "with centered_reward, c is the running mean of D on reference samples (r^S ~ 1 "
        "for reference-like motion) or on policy samples (r^S ~ 1 for the policy's typical "
        "motion, so exp(D)'s relative differences stay at a scale the velocity reward "
        "cannot drown, wherever the soft boundary puts D)"))
    standardize: bool = Field(False, description=(
        "with centered_reward: r^S = exp(min((D - c) / s, max_logit)), s the running "
        "std of D on policy samples, so r^S grades a sample by how many of the policy's own "
        "spreads it sits above or below c, however wide the critic has spread D"))
    warm_start: bool = Field(True, description=(
        "train --init-from takes over the source's motion critic when the loss is the same; "
        "false: a fresh critic under every loss (a fair loss comparison from one warm start)"))
    bce_reward_clip: float = Field(10.0, gt=0, description=(
        "bce's r^S = -log(1 - sigmoid(D)) is clipped at this"))

    @field_validator("loss")
    @classmethod
    def _known_loss(cls, v: str) -> str:
        check_known("loss", v, LOSSES)
        return v

    @model_validator(mode="after")
    def _reward_fits_loss(self) -> CriticConfig:
        if self.standardize and not self.centered_reward:
            raise ValueError("standardize: set centered_reward too (it scales D - c)")
        if self.centered_reward and not LOSSES[self.loss].centrable:
            ok = ", ".join(n for n, lo in LOSSES.items() if lo.centrable)
            raise ValueError(f"centered_reward: the {self.loss} reward 1 - (D - 1)^2 / 4 "
                             "peaks at D = 1, so a shifted D would pay most below the "
                             f"reference; use it with {ok}")
        return self


class TrainConfig(_Section):
    runner: RunnerConfig = RunnerConfig()
    policy: PolicyConfig = PolicyConfig()
    ppo: PpoConfig = PpoConfig()
    critic: CriticConfig = CriticConfig()
    env: EnvConfig = EnvConfig(
        num_envs=256, commands=CommandConfig(lin_vel_x=(0.0, 1.0), yaw_rate=(-0.5, 0.5)),
        randomization=RandomizationConfig(enabled=False, pushes=True))

    @classmethod
    def moved_field(cls, name: str) -> str | None:
        """Where a field of the flat config (before stop 45) lives now, for the error."""
        return moved_field(name)

    @model_validator(mode="after")
    def _sections_fit(self) -> TrainConfig:
        samples = self.env.num_envs * self.runner.steps_per_env
        if samples < 2 * self.ppo.minibatches:
            raise ValueError(f"ppo.minibatches {self.ppo.minibatches} need at least 2 samples "
                             f"each; a rollout has {samples} (env.num_envs x "
                             "runner.steps_per_env)")
        if self.critic.condition == "label" and not COMMAND_TERMS[self.env.commands.mode].labelled:
            raise ValueError("critic.condition: label needs env.commands.mode: reference (the "
                             "commands must be drawn per motion label)")
        return self


#: Where each field of the flat config (before stop 45) lives now: flat name -> (section, name).
FLAT_FIELDS: dict[str, tuple[str, str]] = {
    **{n: ("runner", n) for n in RunnerConfig.model_fields},
    **{n: ("policy", n) for n in PolicyConfig.model_fields},
    **{n: ("ppo", n) for n in PpoConfig.model_fields},
    **{n: ("critic", n) for n in ("loss", "eta", "gp_weight", "gp_space", "buffer_size")},
    "motion_critic_hidden": ("critic", "hidden"), "critic_lr": ("critic", "lr"),
    "critic_updates": ("critic", "updates"), "critic_batch": ("critic", "batch"),
    "style_history": ("critic", "history"), "critic_condition": ("critic", "condition"),
    "style_max_logit": ("critic", "max_logit"),
    "centered_style_reward": ("critic", "centered_reward"), "style_center": ("critic", "center"),
    "style_standardize": ("critic", "standardize"), "warm_start_critic": ("critic", "warm_start"),
}


def moved_field(name: str) -> str | None:
    """'section.name' of a field of the flat config, for an error that says where it went."""
    hit = FLAT_FIELDS.get(name)
    return None if hit is None else f"{hit[0]}.{hit[1]}"


#: Named presets applied before --set overrides.
PRESETS: dict[str, dict] = {
    "demo": {"runner": {"compile": True}},
    "paper": {"policy": {"actor_hidden": (1024, 512, 256), "critic_hidden": (1024, 512, 256)},
              "critic": {"hidden": (1024, 512, 256)},
              # rsl_rl's 5 epochs (the paper names none)
              "ppo": {"learning_rate": 3e-5, "desired_kl": None, "epochs": 5}},
}


#: What a stored config without these fields ran with (the defaults before issue 11).
LEGACY_PPO: dict[str, Any] = {"normalize_returns": False, "timeout_bootstrap": "current",
                              "init": "default", "kl_per": "minibatch", "compile": False}
SECTIONS = ("runner", "policy", "ppo", "critic")


def nest_flat(flat: dict[str, Any]) -> dict[str, Any]:
    """A flat config's fields moved into their sections (unknown names left where they are,
    for validation to name)."""
    d: dict[str, Any] = {}
    for k, v in flat.items():
        if k in FLAT_FIELDS:
            sec, name = FLAT_FIELDS[k]
            d.setdefault(sec, {})[name] = v
        else:
            d[k] = v
    return d


def migrate_train_config(data: dict[str, Any]) -> dict[str, Any]:
    """A stored config (checkpoint, config.json) in today's schema, same behaviour:
    - before stop 45 the config was flat: its fields move into their sections (FLAT_FIELDS);
    - before the one weights table, r = mu_vel (mu_vel_env r^V + regularisers) + mu_style r^S
      with mu_vel in two configs: now env.rewards.velocity = mu_vel mu_vel_env, style =
      mu_style, each regulariser weight times mu_vel;
    - env.style_history duplicated the trainer's (which the critic used): dropped;
    - env.sim.collision had one possible value ("primitives"), read nowhere: dropped;
    - runs from before the privileged critic had none;
    - runs from before bench ppo (issue 11) clipped the value loss with `clip`, used raw
      rewards, bootstrapped time-outs from the current observation, torch's default init and
      an uncompiled loss: those settings, where the stored config does not name them."""
    d = copy.deepcopy(data)
    flat = not any(k in d for k in SECTIONS)
    rewards = d.setdefault("env", {}).setdefault("rewards", {})
    if "mu_vel" in d or "mu_style" in d or "mu_vel" in rewards:
        mv, ms = float(d.pop("mu_vel", 0.5)), float(d.pop("mu_style", 0.5))
        env_mu = float(rewards.pop("mu_vel", 1.0))
        regs = {"action_rate": -0.01, "action_jerk": -0.005, "torque": -1e-6,
                "joint_acceleration": -1e-7, "termination": -5.0}  # the old defaults
        for k, default in regs.items():
            rewards[k] = mv * float(rewards.get(k, default))
        rewards["velocity"], rewards["style"] = mv * env_mu, ms
    d["env"].setdefault("reference", {"sampling": "clip"})  # before frame-level labels
    d["env"].pop("style_history", None)
    d["env"].get("sim", {}).pop("collision", None)  # had one value, "primitives"
    if flat:
        d.setdefault("privileged_critic", False)
        d.setdefault("value_clip", d.get("clip", 0.2))  # the value loss was clipped with `clip`
        for k, before in LEGACY_PPO.items():
            d.setdefault(k, before)
        d = nest_flat(d)
    return d


def train_config_from_dict(data: dict[str, Any]) -> TrainConfig:
    return TrainConfig.model_validate(migrate_train_config(data))
