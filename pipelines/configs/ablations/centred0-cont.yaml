# Issue 12 ablation arm `centred0-cont`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=centred0-cont.
extends: base.yaml
centered_style_reward: true
style_center: policy
style_max_logit: 0.0
