# Issue 12 pilot: the imitation fixes that looked strongest, on walking.
# hmimic train --config pipelines/configs/pilot-walk.yaml -o runs/pilot-walk
# - the reference mix, the commands and the reset states agree: stand + walk references only,
#   commands drawn per label from its measured speeds, RSI frames of the commanded label;
# - frames sampled by duration, frames slower than 0.25 m/s labelled stand (start-walk-stop);
# - the gradient penalty on the normalised features the critic's network sees;
# - randomised physics per episode from a pool of 16 variants, and base pushes;
# - the PPO defaults of bench ppo (no value clip, normalised returns, final-observation
#   bootstrap, orthogonal init).
# - 64 environments and init_std 0.2 as the committed run had: the demo preset's 256 x 24
#   samples per iteration and std 0.5 learned far slower per sample (mean episode 35 steps at
#   1.4 M samples against the committed run's 277 at 1 M).
policy:
  init_std: 0.2
critic:
  loss: wgan-sb
  gp_space: normalized
env:
  num_envs: 64
  commands:
    mode: reference
    yaw_rate: [-0.3, 0.3]
  reference:
    sampling: frame
    label_probabilities: {stand: 0.25, walk: 0.75}
  randomization:
    enabled: true
    per_episode: true
    pool_size: 16
    pushes: true
