# Issue 39's mode-collapse arm under the original GAN loss (AMP's binary cross-entropy), with a
# freshly initialised critic: see jaxon-all-gaits-wgan.yaml.
# make collapse-arm ARM=bce
extends: jaxon-all-gaits.yaml
critic:
  loss: bce
  warm_start: false
