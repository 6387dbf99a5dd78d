# Issue 12 ablation arm `arms-sym`: arm `arms` (arms.yaml) with what it adds below; make
# ablation ARM=arms-sym.
extends: arms.yaml
ppo:
  symmetry_loss: 1.0
