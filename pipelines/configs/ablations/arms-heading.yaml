# Issue 12 ablation arm `arms-heading`: arm `arms` (arms.yaml) with what it adds below; make
# ablation ARM=arms-heading.
extends: arms.yaml
env:
  rewards:
    yaw_rate_filter_s: 3.0
    lambda_yaw: 0.025
