# Issue 14 (stop 37): g1-walk-push-gait.yaml with three times the action noise (init_std 0.6:
# 0.21-0.33 rad on the legs' effort-scaled units of 0.35-0.55 rad, unitree_rl_gym's 1.0 x 0.25
# rad). In every G1 lineage so far (init_std 0.2) the KL rule held the adaptive rate at lr_min
# (1e-5) for the whole run (KL 0.011-0.015 against desired 0.01): the KL of a given change of
# the mean grows as 1/std^2, so at 0.2 the policy's mean could move about a third as far an
# update as at 0.6, and the clock's stepping was never explored (the contact agreement stayed
# at standing still's 1.1 of 2 feet for 7.3 M samples, stop 36).
# make g1 G1_CONFIG=pipelines/configs/g1-walk-push-gait-wide.yaml G1_RUN=runs/g1-walk-push-gait-wide \
#   G1_ITERS=20000 MAX_HOURS=1.8 G1_TWO_CORES=1
extends: g1-walk-push-gait.yaml
policy:
  init_std: 0.6
