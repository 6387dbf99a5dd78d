# Issue 12 ablation arm `combined`: arm `centred0-airtime` (centred0-airtime.yaml) with what it
# adds below; make ablation ARM=combined.
extends: centred0-airtime.yaml
env:
  reference:
    mirror: true
  commands:
    ramp_prob: 0.5
  rewards:
    beta_yaw: 1.0
