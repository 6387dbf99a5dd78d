"""The action offset (issue 12, hypothesis 7): a = 0 at the reference's mean pose."""

from __future__ import annotations

import torch

from hmimic.stages._robot import resolve_robot


def test_action_offset_at_the_reference_mean_travels_to_the_export(sim_model, retargeted,
                                                                   tmp_path):
    """action_offset=reference_mean: the env gets offset + scale a, the checkpoint stores the
    offset, and the exported policy (the same network) maps a zero actor output to it."""
    import numpy as np

    from hmimic.sim.env_config import EnvConfig
    from hmimic.stages._checkpoint import save_checkpoint
    from hmimic.stages._policy import load_policy
    from hmimic.stages._sim import build_runner
    from tests.rl.params import flat_config

    cfg = flat_config(action_offset="reference_mean", steps_per_env=4, actor_hidden=(8,),
                      critic_hidden=(8,), motion_critic_hidden=(8,), critic_batch=8,
                      env=EnvConfig(num_envs=2, nthread=0), compile=False)
    robot, _ = sim_model
    run = build_runner(cfg, None, retargeted)
    off = run.action_offset_q
    assert np.abs(off - robot.stand_q()).max() > 0.1  # not the stand pose
    run.train_iteration()
    (tmp_path / "r").mkdir()
    save_checkpoint(run, tmp_path / "r" / "checkpoint.pt", None)
    tp = load_policy(tmp_path / "r", resolve_robot("jaxon"))
    with torch.no_grad():
        for p in tp.policy.actor.parameters():
            p.zero_()
    got = tp.act(np.zeros((1, run.env.obs_spec.size)))[0]
    np.testing.assert_allclose(got, np.clip(off, robot.q_lower, robot.q_upper), atol=1e-5)


def test_effort_scale_is_per_joint_and_travels_to_the_export(sim_model, retargeted, tmp_path):
    """action_scale_by=effort: scale_q = action_scale x effort limit / kp read off the MuJoCo
    model; the env gets offset + scale_q a, and the loaded policy applies the same vector (a
    constant actor output 1 lands each joint scale_q away from the offset)."""
    import numpy as np
    import pytest

    from hmimic.rl.actions import action_scale_q
    from hmimic.sim.env_config import EnvConfig
    from hmimic.stages._checkpoint import save_checkpoint
    from hmimic.stages._policy import load_policy
    from hmimic.stages._sim import build_runner
    from tests.rl.params import flat_config

    np.testing.assert_allclose(action_scale_q("effort", 0.25, np.array([40.0, 17.0]),
                                              np.array([88.0, 5.0])), [0.55, 0.25 * 5 / 17])
    np.testing.assert_array_equal(action_scale_q("uniform", 0.3, np.ones(3), np.ones(3)),
                                  [0.3] * 3)
    with pytest.raises(ValueError, match="kp"):
        action_scale_q("effort", 0.25, np.array([0.0]), np.array([1.0]))

    cfg = flat_config(action_scale_by="effort", steps_per_env=4, actor_hidden=(8,),
                      critic_hidden=(8,), motion_critic_hidden=(8,), critic_batch=8,
                      env=EnvConfig(num_envs=2, nthread=0), compile=False)
    run = build_runner(cfg, None, retargeted)
    m = run.env.model
    want = 0.25 * m.actuator_forcerange[:, 1] / m.actuator_gainprm[:, 0]
    np.testing.assert_allclose(run.action_scale_q, want)
    assert np.ptp(want) > 0.01  # JAXON's joints differ: the scale really is per joint
    run.train_iteration()
    (tmp_path / "r").mkdir()
    save_checkpoint(run, tmp_path / "r" / "checkpoint.pt", None)
    tp = load_policy(tmp_path / "r", resolve_robot("jaxon"))
    last = [mod for mod in tp.policy.actor.modules() if isinstance(mod, torch.nn.Linear)][-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.fill_(1.0)
    got = tp.act(np.zeros((1, run.env.obs_spec.size)))[0]
    lo, hi = tp.robot.q_lower, tp.robot.q_upper
    np.testing.assert_allclose(got, np.clip(run.action_offset_q + want, lo, hi), atol=1e-5)
