# Issue 12 ablation arm `control`: the base (pilot-walk.yaml on one core) with what it changes
# (nothing: the control arm); make ablation ARM=control.
extends: base.yaml
