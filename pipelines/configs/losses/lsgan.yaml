# The paper's loss comparison (Fig. 5): loss lsgan from the ablations' warm start
# (models/jaxon-walk) with a fresh motion critic (a fair comparison); bce and lsgan keep their
# own bounded rewards. make loss LOSS=lsgan SEED=0.
extends: ../ablations/base.yaml
critic:
  loss: lsgan
  warm_start: false
