# Issue 14: g1-vel-push-2core with the capture-point term (hmimic.sim.rewards.capture): under a
# standing command each step costs the distance [m] of the linear inverted pendulum's capture
# point outside the support of the soles in contact (capped at 0.25 m), weight -4 (0.05 m out:
# -0.2 a step, about the style reward's size). Stop 32's kick split showed the G1 policies
# balance on their ankles to about the no-step bound and never step: a fall there is the only
# signal, ~1 s after the kick; this term is dense from the kick on, zero on the ankles' side of
# the bound, and only a step (new support under the capture point) clears it beyond.
# make g1 G1_CONFIG=pipelines/configs/g1-vel-push-capture.yaml G1_RUN=runs/g1-vel-push-capture
#   G1_TWO_CORES=1 MAX_HOURS=1.9
extends: g1-vel-push-2core.yaml
env:
  rewards:
    capture: -4.0
# Stop 33 (seed 0, from scratch, both cores, stopped at iteration 2,574: 7.9 M samples, 1.30 h):
# stand under the standard pushes, 128 episodes, seed 777: 0 / 3 / 12 / 12 / 16 % at 1.5 / 3.1 /
# 4.6 / 6.1 / 7.7 M samples, against g1-vel-push-2core's 4 / 19 / 21 / 24 % at 3.1-7.7 M; it did
# not step more (16 of 50 kicks beyond the no-step bound answered by a step, all 16 fell). Off
# by default; not a recipe (docs/models.md).
