# Issue 12 ablation arm `centred`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=centred.
extends: base.yaml
critic:
  centered_reward: true
  center: policy
  max_logit: 2.0
