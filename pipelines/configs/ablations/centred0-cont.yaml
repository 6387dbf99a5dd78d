# Issue 12 ablation arm `centred0-cont`: arm `centred0` (centred0.yaml) with the same settings
# (it ran on other clips or from another start); make ablation ARM=centred0-cont.
extends: centred0.yaml
