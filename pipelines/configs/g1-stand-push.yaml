# Issue 14: G1 standing under the standard pushes (every 4-8 s, up to 0.5 m/s per horizontal
# axis), with JAXON's kept imitation recipe: g1-stand.yaml's task (stand references only, zero
# commands, every episode from the stand pose) with randomised physics per episode and base
# pushes from the start, the centred style reward (issue 12: r^S = exp(min(D - c, 0)), c the
# running mean of D on policy samples; g1-stand's uncentred exp(D) fell to 0.01-0.03), the clips'
# mirrored copies and the actor's left-right symmetry loss.
# make g1 G1_CONFIG=pipelines/configs/g1-stand-push.yaml G1_RUN=runs/g1-stand-push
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
  reference_init_prob: 0.0
  commands:
    mode: reference
    yaw_rate: [0.0, 0.0]
  reference:
    sampling: frame
    label_probabilities: {stand: 1.0}
    mirror: true
  randomization:
    enabled: true
    per_episode: true
    pool_size: 16
    pushes: true
