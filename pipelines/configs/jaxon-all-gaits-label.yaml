# Issue 39's label-critic arm (a deviation from the paper, which has one critic for every
# motion; reported beside the main lineage, never in its place): the motion critic also sees
# a one-hot of the motion label (reference frames: their own; policy samples: the label their
# command was drawn for), so a walk under a run command is judged against the runs. Why: in
# every segment of the main lineage the held-out AUC stayed 1.00 for every label while the
# run-band velocity error stayed 0.41-0.50 m/s: an unconditioned critic scores a brisk walk
# at a run command as well as at a walk command, so the style reward never asks for a run.
# From the committed models/jaxon-all-gaits (`make all-gaits-arm ARM=label`); the critic
# starts afresh (its input is wider), everything else is taken over. Settings as the main
# lineage's last segment: 256 environments, the run band at 2.15-2.7 m/s; the action noise as
# the checkpoint has it (the base config's warm_start_std of 0.2 was for the walker, whose
# legs' noise had shrunk to 0.05; raising a running policy's to 0.2 would confound the arm).
extends: jaxon-all-gaits.yaml
policy:
  warm_start_std: null
critic:
  condition: label
  warm_start: false
env:
  num_envs: 256
  commands:
    label_speed_m_s:
      walk: [0.3, 2.15]
      run: [2.15, 2.7]
