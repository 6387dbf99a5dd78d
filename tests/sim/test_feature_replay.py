"""The reference's style features (computed from the retargeted clip) against the env's own
features of the same states put into the simulator: they must agree, or the critic can tell
reference from policy by a feature mismatch alone."""

from __future__ import annotations

import numpy as np
import torch

from hmimic.rl.build import make_env
from hmimic.rl.critic import MotionCritic, critic_loss
from hmimic.sim.env_config import EnvConfig
from hmimic.sim.replay import feature_mismatch, replayed_style_features
from hmimic.stages._sim import load_reference
from tests.rl.params import critic_params


def _replayed(sim_model, retargeted):
    robot, model = sim_model
    ref = load_reference(retargeted)
    out = []
    for c, feats, (qpos, qvel) in zip(ref.clips, ref.features, ref.states, strict=True):
        env = make_env(EnvConfig(num_envs=len(qpos), nthread=0), robot, model, None, seed=0)
        out.append((c.name, feats, replayed_style_features(env, qpos, qvel)))
    return out, env.style_spec.slices()


def test_replayed_reference_features_match_the_dataset(sim_model, retargeted):
    clips, groups = _replayed(sim_model, retargeted)
    for name, feats, sim in clips:
        mm = feature_mismatch(feats, sim, groups)
        for g, m in mm.items():  # the IMU and sole sites are where the retargeting frames are
            assert m["max"] < 1e-4, (name, g, m)


def test_a_critic_cannot_tell_reference_from_replayed_reference(sim_model, retargeted):
    clips, _ = _replayed(sim_model, retargeted)
    ref = torch.tensor(np.concatenate([f for _, f, _ in clips]), dtype=torch.float32)
    sim = torch.tensor(np.concatenate([s for _, _, s in clips]), dtype=torch.float32)
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(0)
    critic = MotionCritic(ref.shape[1], (64, 64))
    critic.norm.update(torch.cat([ref, sim]))
    opt = torch.optim.Adam(critic.net.parameters(), lr=1e-3)
    p = critic_params(loss="bce", gp_weight=0.0)
    for _ in range(300):
        i = torch.randint(0, len(ref), (256,), generator=g)
        loss, stats = critic_loss(critic, ref[i], sim[i], p)
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():  # held-out-free but exhaustive: every frame of both
        acc = 0.5 * (float((critic(ref) > 0).float().mean())
                     + float((critic(sim) < 0).float().mean()))
    assert acc <= 0.6, acc
