# Issue 12 ablation arm `airtime`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=airtime.
extends: base.yaml
env:
  rewards:
    feet_air_time: 1.0
