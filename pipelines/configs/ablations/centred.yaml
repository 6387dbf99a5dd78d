# Issue 12 ablation arm `centred`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=centred.
extends: base.yaml
centered_style_reward: true
style_center: policy
style_max_logit: 2.0
