# Issue 14: G1 standing under the standard pushes and walking, from scratch in one 2 h lineage.
# g1-stand-push.yaml's recipe (centred style reward, mirrored clips, the actor's symmetry loss,
# effort action scales, randomised physics per episode) with the stand and walk references mixed
# half and half, so the critic has stepping to accept after a push, commands drawn per label
# (walks at their measured speeds), reference-state initialisation on 30 % of the resets, and
# pushes twice as often as the standard ones (every 2-5 s, up to 0.5 m/s per axis).
# make g1 G1_CONFIG=pipelines/configs/g1-walk-push.yaml G1_RUN=runs/g1-walk-push MAX_HOURS=1.9
policy:
  init_std: 0.2
  action_scale_by: effort
ppo:
  symmetry_loss: 1.0
critic:
  loss: wgan-sb
  gp_space: normalized
  centered_reward: true
  center: policy
  max_logit: 0.0
env:
  num_envs: 64
  reference_init_prob: 0.3
  commands:
    mode: reference
    yaw_rate: [-0.3, 0.3]
  reference:
    sampling: frame
    label_probabilities: {stand: 0.5, walk: 0.5}
    mirror: true
  randomization:
    enabled: true
    per_episode: true
    pool_size: 16
    pushes: true
    push_interval_s: [2.0, 5.0]
