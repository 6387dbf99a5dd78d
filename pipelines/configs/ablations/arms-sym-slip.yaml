# Issue 12 ablation arm `arms-sym-slip`: arm `arms-sym` (arms-sym.yaml) with what it adds below;
# make ablation ARM=arms-sym-slip.
extends: arms-sym.yaml
env:
  rewards:
    feet_slip: -1.0
