# Issue 12 ablation arm `arms-push`: arm `arms` (arms.yaml) with what it adds below; make
# ablation ARM=arms-push.
extends: arms.yaml
env:
  randomization:
    push_velocity_m_s: 1.0
