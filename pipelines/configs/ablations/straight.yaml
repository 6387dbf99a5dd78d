# Issue 12 ablation arm `straight`: arm `combined` (combined.yaml) with what it adds below; make
# ablation ARM=straight.
extends: combined.yaml
env:
  reference:
    straighten: true
