# Issue 12 ablation arm `arms-sym-push-slip`: arm `arms-sym` (arms-sym.yaml) with what it adds
# below; make ablation ARM=arms-sym-push-slip.
extends: arms-sym.yaml
env:
  randomization:
    push_velocity_m_s: 1.0
  rewards:
    feet_slip: -1.0
