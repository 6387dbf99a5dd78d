# Issue 14: g1-vel-push.yaml with the legs' PD gains of Unitree's own G1 training and deployment
# code (unitree_rl_gym, legged_gym/envs/g1/g1_config.py: hip 100 / 2, knee 150 / 4, ankle 40 / 2
# N m/rad / N m s/rad) in place of mjlab's 10 Hz gains (hip pitch 40, knee 99, ankle 28.5). Why:
# at mjlab's hip gain the pelvis-up body (about 20 kg, CoM about 0.3 m above the hips: gravity
# stiffness about 60 N m/rad) is passively unstable at the hips, so a policy must stabilise every
# joint chain actively from the first iteration. Waist and arms keep the spec's gains (no prefix
# matches them); effort limits, armature and the effort action scale (effort / kp) follow the
# spec. Measured (stop 31, 5.8 M samples in 1.80 h): 19.5 % of 128 stand episodes on seed 777,
# against 18.8 % for g1-vel-push: not the lever (docs/models.md).
# make g1 G1_CONFIG=pipelines/configs/g1-vel-push-stiff.yaml G1_RUN=runs/g1-vel-push-stiff MAX_HOURS=1.8
extends: g1-vel-push.yaml
env:
  sim:
    gains:
      - {prefix: left_hip_, kp: 100.0, kd: 2.0}
      - {prefix: right_hip_, kp: 100.0, kd: 2.0}
      - {prefix: left_knee, kp: 150.0, kd: 4.0}
      - {prefix: right_knee, kp: 150.0, kd: 4.0}
      - {prefix: left_ankle, kp: 40.0, kd: 2.0}
      - {prefix: right_ankle, kp: 40.0, kd: 2.0}
