# Issue 12 ablation arm `label-standardised`: arm `standardised` (standardised.yaml) with what
# it adds below; make ablation ARM=label-standardised.
extends: standardised.yaml
critic:
  condition: label
