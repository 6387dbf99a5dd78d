# Issue 12 ablation arm `arms-push`: the base (pilot-walk.yaml on one core) with what it changes
# (below); make ablation ARM=arms-push.
extends: base.yaml
centered_style_reward: true
style_center: policy
style_max_logit: 0.0
env:
  rewards:
    feet_air_time: 2.0
    beta_yaw: 1.0
  reference:
    mirror: true
    straighten: true
  commands:
    ramp_prob: 0.5
  randomization:
    push_velocity_m_s: 1.0
