# Issue 12 ablation arm `arms-push-slip`: arm `arms-push` (arms-push.yaml) with what it adds
# below; make ablation ARM=arms-push-slip.
extends: arms-push.yaml
env:
  rewards:
    feet_slip: -1.0
