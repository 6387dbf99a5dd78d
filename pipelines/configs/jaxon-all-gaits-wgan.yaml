# Issue 39's mode-collapse arms (the paper's claim that the soft-boundary Wasserstein loss keeps
# every gait where the others lose some): the main lineage's settings under another loss, from
# the committed walker, at least 20 M samples each, outside the 30 h budget. The wgan-sb arm is
# the main lineage's own first 20 M samples (`runs/jaxon-all-gaits`, the same config from the
# same walker). A changed loss starts the motion critic afresh (hmimic.rl.warm_start).
# make collapse-arm ARM=wgan
extends: jaxon-all-gaits.yaml
critic:
  loss: wgan
