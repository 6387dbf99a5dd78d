# Issue 14 (stop 35): g1-walk-push-vlr.yaml with a push curriculum. Every G1 lineage so far
# falls after nearly every kick beyond G1's no-step bound (0.37-0.42 m/s) and after half of
# those at 0.75-1 of it, while kicks under half the bound are wasted practice: each
# environment's kick level (its max per axis) now starts at 0.2 m/s, rises 0.02 after each
# kick it survives and falls 0.06 at each fall, so it settles where 3 of 4 kicks are
# survived, up to 1.0 m/s per axis (the standard pushes: 0.5, sim.randomization.Pushes).
# The evaluation keeps the standard fixed pushes (stages._policy.evaluation_env).
# make g1 G1_CONFIG=pipelines/configs/g1-walk-push-curr.yaml G1_RUN=runs/g1-walk-push-curr \
#   G1_ITERS=20000 MAX_HOURS=1.8 G1_TWO_CORES=1
loss: wgan-sb
gp_space: normalized
init_std: 0.2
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
    push_velocity_m_s: 1.0
    push_curriculum: true
    push_curriculum_start_m_s: 0.2
    push_curriculum_step_m_s: 0.02
    push_curriculum_target: 0.75
