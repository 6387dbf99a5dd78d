# Issue 12 ablation arm `yaw`: arm `centred0-airtime` (centred0-airtime.yaml) with what it adds
# below; make ablation ARM=yaw.
extends: centred0-airtime.yaml
env:
  rewards:
    beta_yaw: 1.0
