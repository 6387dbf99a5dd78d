# Issue 39's cadence arm (a deviation from the paper, whose policy has no clock; reported beside
# the main lineage, never in its place): a gait clock that follows the command's speed
# (env.gait.cadence, hmimic/sim/gait.py) and the contact term that pays each foot agreeing
# with it. Why: through segments C-E the run-band velocity error stayed 0.43-0.50 m/s, and
# every checkpoint "runs" by the force rule only as a shuffle of short quick steps (2.4-2.6
# steps/s per foot, 0.73 m strides at 2.0 m/s, against the run clips' 1.25-1.35 Hz and 2.1-2.3
# m): nothing in the paper's reward asks for the clips' cadence or a flight phase, and the
# unconditioned critic scores a brisk shuffle as well as a run. The clock asks for both: the
# person's stride cycle and the share of it each foot is down, from the clips.
#
# The table (speed [m/s], gait cycle [s], stance fraction), from the retargeted clips by the
# gait protocol's kinematic rule (reports/all-gaits-12345/gait, reference rows) and the run
# clips' fit (step frequency 0.884 + 0.154 v Hz, residual 0.03 Hz, 8 clips):
#   0.3  1.12 0.58  CMU 131_01 (0.33 m/s: 0.90 Hz, duty 0.57)
#   1.05 1.10 0.57  SFU 0005 (0.80: 0.87 Hz, 0.59), CMU 02_01 (1.05: 0.91 Hz, 0.56)
#   1.65 0.81 0.52  the brisk walks (105_17 at 1.54: 1.32 Hz, 0.50; 07_12 at 1.76: 1.14 Hz,
#                   0.45), cycle of their mean frequency; stance held at 0.52, as a walk has
#                   double support (the kinematic rule reads 0.45 on 07_12)
#   2.39 0.80 0.22  the run fit at 2.39 (1.25 Hz); the runs' duty 0.18-0.29, mean 0.22
#   3.0  0.74 0.22  the run fit at 3.0 (1.35 Hz)
#   3.5  0.70 0.21  the run fit at 3.5 (1.42 Hz)
# Between 1.65 and 2.39 m/s the stance falls through 0.5 at 1.70 m/s and 0.4 (a 20 % flight
# phase, the run rule) at 1.95 m/s: the clock's walk-to-run transition is the person's (about
# 2 m/s). Under a standing command the phase holds and the term asks for both feet down.
#
# From a checkpoint of the main lineage (`make all-gaits-arm ARM=cadence` takes the committed
# models/jaxon-all-gaits; ALL_GAITS_KEPT=runs/... another): the policy's first layers gain the
# clock's two inputs with zero weights (it acts as before at the start), everything else is
# taken over, the critic included (same loss and input). Settings otherwise as the main
# lineage's last segment: 256 environments, the run band at 2.15-2.7 m/s, lambda_l 0.1
# (segment E); the action noise as the checkpoint has it. The contact term at 0.25 a foot: its
# maximum, 0.5 a step, equals r^V's weight; the swing-height term stays off (a run's swing foot
# rises far above any one target).
extends: jaxon-all-gaits.yaml
policy:
  warm_start_std: null
env:
  num_envs: 256
  gait:
    cadence:
      - [0.3, 1.12, 0.58]
      - [1.05, 1.10, 0.57]
      - [1.65, 0.81, 0.52]
      - [2.39, 0.80, 0.22]
      - [3.0, 0.74, 0.22]
      - [3.5, 0.70, 0.21]
  commands:
    label_speed_m_s:
      walk: [0.3, 2.15]
      run: [2.15, 2.7]
  rewards:
    lambda_lin: 0.1
    gait_contact: 0.25
