# Issue 14: G1 standing under pushes, with walk commands. g1-effort.yaml's task (stand and walk
# references, commands drawn per label, randomised physics per episode, base pushes) with half
# the commands standing, warm-started from models/g1-stand (which stands 20 s on flat ground
# without pushes but falls to 0.2 m/s kicks).
# make g1 G1_CONFIG=pipelines/configs/g1-push.yaml G1_RUN=runs/g1-push G1_FROM=models/g1-stand
extends: g1-effort.yaml
env:
  reference:
    label_probabilities: {stand: 0.5, walk: 0.5}
