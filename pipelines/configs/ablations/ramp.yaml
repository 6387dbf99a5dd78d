# Issue 12 ablation arm `ramp`: arm `centred0-airtime` (centred0-airtime.yaml) with what it adds
# below; make ablation ARM=ramp.
extends: centred0-airtime.yaml
env:
  commands:
    ramp_prob: 0.5
