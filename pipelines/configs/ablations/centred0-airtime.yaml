# Issue 12 ablation arm `centred0-airtime`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=centred0-airtime.
extends: base.yaml
centered_style_reward: true
style_center: policy
style_max_logit: 0.0
env:
  rewards:
    feet_air_time: 2.0
