# Issue 14: G1 standing under pushes, with walk commands. g1-effort.yaml's task (stand and walk
# references, commands drawn per label, randomised physics per episode, base pushes) with half
# the commands standing, warm-started from models/g1-stand (which stands 20 s on flat ground
# without pushes but falls to 0.2 m/s kicks).
# make g1 G1_CONFIG=pipelines/configs/g1-push.yaml G1_RUN=runs/g1-push G1_FROM=models/g1-stand
loss: wgan-sb
gp_space: normalized
init_std: 0.2
action_scale_by: effort
env:
  num_envs: 64
  commands:
    mode: reference
    yaw_rate: [-0.3, 0.3]
  reference:
    sampling: frame
    label_probabilities: {stand: 0.5, walk: 0.5}
  randomization:
    enabled: true
    per_episode: true
    pool_size: 16
    pushes: true
