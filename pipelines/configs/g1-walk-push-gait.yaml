# Issue 14 (stop 36): g1-walk-push-vlr.yaml with a gait clock (unitree_rl_gym's G1 recipe).
# Six lineages (stops 30-35) stand with their feet planted and fall after nearly every kick
# beyond G1's no-step bound (0.37-0.42 m/s): a robot that never steps can survive at most about
# 60 % of the standard 20 s episodes, and none of them learned a recovery step. Here the
# policy sees sin and cos of a 0.8 s gait clock (the feet half a period apart) and is paid for
# each foot whose contact agrees with it (stance in the first 55 % of its cycle) and for
# swinging a foot 8 cm clear, at every command: it steps in place when told to stand, so a
# kick meets a robot that already places its feet (the observation is 98-d: the 96 of G1's 29
# joints plus the clock). The swing height at unitree_rl_gym's ratio to the velocity reward
# (-20 against its tracking 1.0 + 0.5; here r^V is 0.5 x (1 + 0.5)); the contact term far
# above its ratio (0.5 a foot, up to 1.0 a step against r^V's 0.75): at 0.18 a foot (twice the
# ratio) the agreement stayed at standing still's 1.1 of 2 feet for the first 1.4 M samples
# (stop 36), for r^V at a zero command (lambda 0.25 x min_command 0.1: a 0.1 m/s sway costs a
# third of it) and the style reward against the stand clips both pay standing still.
# make g1 G1_CONFIG=pipelines/configs/g1-walk-push-gait.yaml G1_RUN=runs/g1-walk-push-gait \
#   G1_ITERS=20000 MAX_HOURS=1.8 G1_TWO_CORES=1
extends: g1-walk-push-vlr.yaml
env:
  gait:
    clock_period_s: 0.8
    stance_fraction: 0.55
    swing_height_m: 0.08
  rewards:
    gait_contact: 0.5
    swing_height: -10.0
