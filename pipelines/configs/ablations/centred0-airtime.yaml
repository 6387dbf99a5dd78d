# Issue 12 ablation arm `centred0-airtime`: arm `centred0` (centred0.yaml) with what it adds
# below; make ablation ARM=centred0-airtime.
extends: centred0.yaml
env:
  rewards:
    feet_air_time: 2.0
