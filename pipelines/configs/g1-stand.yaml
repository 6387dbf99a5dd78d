# Issue 14 diagnostic: can the G1 policy learn to stand at all? g1-effort.yaml reduced to the
# easiest task: stand references only, zero commands, every episode from the stand pose (no
# reference state initialisation), no pushes and no randomised physics. g1-walk and g1-effort
# kept their episodes at ~75 policy steps (the time the PD-held stand pose takes to fall) for
# 1.5-1.9 M samples; if this run's episodes do not grow either, the obstacle is in the G1 setup
# (observation, actuation, termination), not in the task.
# hmimic train --config pipelines/configs/g1-stand.yaml --robot g1 \
#     --index data/processed/retarget-g1-walk/index.json -o runs/g1-stand
policy:
  init_std: 0.2
  action_scale_by: effort
critic:
  loss: wgan-sb
  gp_space: normalized
env:
  num_envs: 64
  reference_init_prob: 0.0
  commands:
    mode: reference
    yaw_rate: [0.0, 0.0]
  reference:
    sampling: frame
    label_probabilities: {stand: 1.0}
  randomization:
    enabled: false
    pushes: false
