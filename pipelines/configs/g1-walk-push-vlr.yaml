# Issue 14 (stop 34): g1-walk-push.yaml (the best G1 lineage so far, 39 % of the standard stand
# episodes at 11.2 M samples on one core) on both cores and 128 environments (3,072 samples an
# iteration: an update costs about 0.7 s at 64 or 128, so 64 ran at 850 samples/s here), with
# the value function on its own fixed Adam rate. In every G1 lineage the KL rule holds the
# shared rate at lr_min (1e-5) from the first iteration (the action std is 0.14-0.2, so a 1e-5
# step already moves the KL to 0.01-0.02), which also slows the value function 50-fold against
# the configured 5e-4.
# make g1 G1_CONFIG=pipelines/configs/g1-walk-push-vlr.yaml G1_RUN=runs/g1-walk-push-vlr \
#   G1_ITERS=20000 MAX_HOURS=1.8 G1_TWO_CORES=1
extends: g1-walk-push.yaml
runner:
  compile: true
  torch_threads: 2
  inference_threads: 1
  checkpoint_every: 100
ppo:
  value_learning_rate: 5.0e-4
env:
  num_envs: 128
  nthread: 2
