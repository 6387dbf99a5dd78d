# The issue-12 ablations' common base: the pilot's settings (pilot-walk.yaml) on one core each,
# so that two arms train side by side on the 2-core machine. Every arm extends this file and
# warm-starts from models/jaxon-walk: make ablation ARM=<arm> (docs/experiments.md has each
# arm's numbers).
extends: ../pilot-walk.yaml
runner:
  torch_threads: 1
  inference_threads: 1
  checkpoint_every: 100
env:
  nthread: 1
