# Issue 14 (stop 37): g1-walk-push-gait.yaml with three times the action noise (init_std 0.6:
# 0.21-0.33 rad on the legs' effort-scaled units of 0.35-0.55 rad, unitree_rl_gym's 1.0 x 0.25
# rad). In every G1 lineage so far (init_std 0.2) the KL rule held the adaptive rate at lr_min
# (1e-5) for the whole run (KL 0.011-0.015 against desired 0.01): the KL of a given change of
# the mean grows as 1/std^2, so at 0.2 the policy's mean could move about a third as far an
# update as at 0.6, and the clock's stepping was never explored (the contact agreement stayed
# at standing still's 1.1 of 2 feet for 7.3 M samples, stop 36).
# make g1 G1_CONFIG=pipelines/configs/g1-walk-push-gait-wide.yaml G1_RUN=runs/g1-walk-push-gait-wide \
#   G1_ITERS=20000 MAX_HOURS=1.8 G1_TWO_CORES=1
loss: wgan-sb
gp_space: normalized
init_std: 0.6
action_scale_by: effort
centered_style_reward: true
style_center: policy
style_max_logit: 0.0
symmetry_loss: 1.0
value_learning_rate: 5.0e-4
compile: true
torch_threads: 2
inference_threads: 1
checkpoint_every: 100
env:
  num_envs: 128
  nthread: 2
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
  gait:
    clock_period_s: 0.8
    stance_fraction: 0.55
    swing_height_m: 0.08
  rewards:
    gait_contact: 0.5
    swing_height: -10.0
