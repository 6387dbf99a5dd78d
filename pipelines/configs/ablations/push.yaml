# Issue 12 ablation arm `push`: arm `centred0-airtime` (centred0-airtime.yaml) with what it adds
# below; make ablation ARM=push.
extends: centred0-airtime.yaml
env:
  randomization:
    push_velocity_m_s: 1.0
