# The paper's loss comparison (Fig. 5): loss wgan from the ablations' warm start
# (models/jaxon-walk) with a fresh motion critic (a fair comparison); the Wasserstein losses,
# whose reward is exp(D), take the ablations' kept centred reward (arm centred0). make loss
# LOSS=wgan SEED=0.
extends: ../ablations/centred0.yaml
critic:
  loss: wgan
  warm_start: false
