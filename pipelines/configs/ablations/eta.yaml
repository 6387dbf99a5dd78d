# Issue 12 ablation arm `eta`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=eta.
extends: base.yaml
critic:
  eta: 0.5
