# The paper's loss comparison (Fig. 5): loss wgan-sb from the ablations' warm start
# (models/jaxon-walk) with a fresh motion critic (a fair comparison); the Wasserstein losses,
# whose reward is exp(D), take the ablations' kept centred reward (arm centred0). make loss
# LOSS=wgan-sb SEED=0.
extends: ../ablations/centred0.yaml
critic:
  loss: wgan-sb
  warm_start: false
