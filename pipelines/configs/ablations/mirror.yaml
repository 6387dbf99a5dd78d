# Issue 12 ablation arm `mirror`: arm `centred0-airtime` (centred0-airtime.yaml) with what it
# adds below; make ablation ARM=mirror.
extends: centred0-airtime.yaml
env:
  reference:
    mirror: true
