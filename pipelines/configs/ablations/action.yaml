# Issue 12 ablation arm `action`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=action.
extends: base.yaml
policy:
  action_scale: 0.5
  action_offset: reference_mean
