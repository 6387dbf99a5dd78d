# Issue 39: one JAXON policy for every gait (stand, walk, run), warm-started from the committed
# walker models/jaxon-walk (whose settings are pilot-walk.yaml + the issue-12 `arms` arm:
# centred style reward, feet air time, mirrored and straightened clips, ramps, yaw weight 1).
#
# make all-gaits        (hmimic train --config pipelines/configs/jaxon-all-gaits.yaml
#                        --init-from models/jaxon-walk -o runs/jaxon-all-gaits; resumable)
#
# What changes against the walker, and why:
# - the reference mix: the paper's label probabilities (stand 0.15, squat walk 0.20, walk 0.35,
#   run 0.30) without the squat walk, renormalised. Squat walking is not a target: the one
#   forward crouch walk (CMU 136_10, 0.80 m/s) overlaps the walks' speeds, so a speed command
#   alone cannot choose it; CMU 143_41 is a sideways sneak (label `sidestep`), out of the mix.
# - commands over the whole range, in contiguous bands per label (env.commands.label_speed_m_s):
#   stand 0; walk 0.3-2.15 m/s (the walks and brisk walks measure 0.33-1.9); run 2.15-3.5 m/s
#   (the runs measure 2.39-4.49; 3.5 is the issue's sweep top). The split at 2.15 m/s halves
#   the gap between the fastest walk and the slowest run, so no speed of 0-3.5 m/s goes
#   unasked (the measured ranges never ask for 1.9-2.39). Reset states come from frames of the
#   commanded label (runs included).
# - commands resampled every 5 s (four per 20 s episode) so the changes between gaits are
#   practised, half of them ramped at 0.1-1.0 m/s^2 (the sweep's 0.1 included) from the
#   previous command, half as steps.
# - JAXON's motors as DC motors (sim.actuator: dcmotor): the driving torque falls to zero at
#   the URDF velocity limit (legs 17 rad/s, arms and chest 4 rad/s).
# - the action noise raised to at least 0.2 on every joint at the warm start
#   (policy.warm_start_std): the walker's legs had shrunk to 0.04-0.06 (0.01-0.016 rad), and a first
#   start from it (2.3 M samples, docs/experiments.md) held the KL rule's rate at lr_min (1e-5)
#   throughout with KL 0.02 against 0.01 desired: the policy could barely move its mean, and a
#   run needs the legs to explore. 0.2 is the walker lineage's own initial noise.
extends: pilot-walk.yaml
policy:
  warm_start_std: 0.2
critic:
  centered_reward: true
  center: policy
  max_logit: 0.0
env:
  sim:
    actuator: dcmotor
  commands:
    resample_s: 5.0
    ramp_prob: 0.5
    ramp_accel_m_s2: [0.1, 1.0]
    label_speed_m_s:
      walk: [0.3, 2.15]
      run: [2.15, 3.5]
  rewards:
    beta_yaw: 1.0
    feet_air_time: 2.0
  reference:
    mirror: true
    straighten: true
    label_probabilities: {stand: 0.1875, walk: 0.4375, run: 0.375}
