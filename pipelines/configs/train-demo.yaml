# make train-demo: a CPU training run of the soft-boundary Wasserstein loss from scratch
# (5,000 iterations x 6,144 samples, about 1 h on 2 cores): the defaults with a smaller initial
# action noise and fewer resets into reference frames.
policy:
  init_std: 0.2
critic:
  loss: wgan-sb
env:
  reference_init_prob: 0.3
