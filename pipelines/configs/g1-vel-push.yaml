# Issue 14: G1 with models/wgan-sb-stand's task (JAXON's standing specialist: 91 % of 20 s
# episodes under the standard pushes), from scratch in one 2 h lineage: forward commands uniform
# in 0-1 m/s with half of them zero, yaw commands in +-0.5 rad/s, all references at the index's
# mix, pushes every 2-5 s, the uncentred style reward exp(min(D, 3)); plus G1's effort action
# scales and randomised physics per episode.
# make g1 G1_CONFIG=pipelines/configs/g1-vel-push.yaml G1_RUN=runs/g1-vel-push MAX_HOURS=1.9
policy:
  init_std: 0.2
  action_scale_by: effort
critic:
  loss: wgan-sb
  gp_space: normalized
  max_logit: 3.0
env:
  num_envs: 64
  commands:
    mode: uniform
    lin_vel_x: [0.0, 1.0]
    yaw_rate: [-0.5, 0.5]
    stand_prob: 0.5
  reference:
    sampling: frame
  randomization:
    enabled: true
    per_episode: true
    pool_size: 16
    pushes: true
    push_interval_s: [2.0, 5.0]
