"""The action offset (issue 12, hypothesis 7): a = 0 at the reference's mean pose."""

from __future__ import annotations

import torch


def test_action_offset_at_the_reference_mean_travels_to_the_export(sim_model, retargeted,
                                                                   tmp_path):
    """action_offset=reference_mean: the env gets offset + scale a, the checkpoint stores the
    offset, and the exported policy (the same network) maps a zero actor output to it."""
    import numpy as np

    from hmimic.rl.config import TrainConfig
    from hmimic.sim.env_config import EnvConfig
    from hmimic.stages._checkpoint import save_checkpoint
    from hmimic.stages._policy import load_policy
    from hmimic.stages._sim import build_runner

    cfg = TrainConfig(action_offset="reference_mean", steps_per_env=4, actor_hidden=(8,),
                      critic_hidden=(8,), motion_critic_hidden=(8,), critic_batch=8,
                      env=EnvConfig(num_envs=2, nthread=0), compile=False)
    robot, _ = sim_model
    run = build_runner(cfg, None, retargeted)
    off = run.action_offset_q
    assert np.abs(off - robot.stand_q()).max() > 0.1  # not the stand pose
    run.train_iteration()
    (tmp_path / "r").mkdir()
    save_checkpoint(run, tmp_path / "r" / "checkpoint.pt", None)
    tp = load_policy(tmp_path / "r", "jaxon")
    with torch.no_grad():
        for p in tp.policy.actor.parameters():
            p.zero_()
    got = tp.act(np.zeros((1, run.env.obs_spec.size)))[0]
    np.testing.assert_allclose(got, np.clip(off, robot.q_lower, robot.q_upper), atol=1e-5)
