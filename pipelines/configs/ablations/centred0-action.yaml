# Issue 12 ablation arm `centred0-action`: arm `centred0` (centred0.yaml) with what it adds
# below; make ablation ARM=centred0-action.
extends: centred0.yaml
policy:
  action_scale: 0.5
  action_offset: reference_mean
