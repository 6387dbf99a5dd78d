# Issue 12 ablation arm `standardised`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=standardised.
extends: base.yaml
critic:
  centered_reward: true
  center: policy
  standardize: true
  max_logit: 1.0
