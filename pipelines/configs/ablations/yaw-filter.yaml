# Issue 12 ablation arm `yaw-filter`: arm `arms` (arms.yaml) with what it adds below; make
# ablation ARM=yaw-filter.
extends: arms.yaml
env:
  rewards:
    yaw_rate_filter_s: 1.0
