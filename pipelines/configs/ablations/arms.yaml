# Issue 12 ablation arm `arms`: arm `straight` (straight.yaml) with the same settings (it ran on
# other clips or from another start); make ablation ARM=arms.
extends: straight.yaml
