# Issue 12 ablation arm `standardised`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=standardised.
extends: base.yaml
centered_style_reward: true
style_center: policy
style_standardize: true
style_max_logit: 1.0
