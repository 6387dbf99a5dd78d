# Issue 12 ablation arm `velocity-only`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=velocity-only.
extends: base.yaml
env:
  rewards:
    style: 0.0
