# Issue 12 ablation arm `centred0`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=centred0.
extends: base.yaml
critic:
  centered_reward: true
  center: policy
  max_logit: 0.0
