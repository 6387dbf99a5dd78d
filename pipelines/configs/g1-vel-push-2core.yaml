# Issue 14: g1-vel-push (models/wgan-sb-stand's task on G1) on both cores of the 2-core
# machine: 128 environments (twice the samples per iteration, so each KL-limited PPO step rests
# on a gradient from twice the data), MuJoCo's pool and the updates on 2 threads, the PPO loss
# compiled. Same task, rewards, pushes and randomisation as g1-vel-push.yaml.
# make g1 G1_CONFIG=pipelines/configs/g1-vel-push-2core.yaml G1_RUN=runs/g1-vel-push-2core
#   G1_TWO_CORES=1 MAX_HOURS=1.9
extends: g1-vel-push.yaml
runner:
  compile: true
  torch_threads: 2
  inference_threads: 1
  checkpoint_every: 100
env:
  num_envs: 128
  nthread: 2
# Stop 32 (seed 0, from scratch, 1.90 h, 1,640 samples/s against one core's 895 on that host):
# 3,674 iterations, 11.3 M samples; stand under the standard pushes, 128 episodes: 24 % (seed
# 777), 27 % (seed 12345); survival against samples as the one-core lineages' (docs/models.md).
