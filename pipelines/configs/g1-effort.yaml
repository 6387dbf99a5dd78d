# Issue 14: Unitree G1, g1-walk.yaml with one change: per-joint action scales from each joint's
# torque limit (action_scale_by: effort, mjlab's G1 recipe: 0.25 x effort limit / kp, so hips
# move 0.55 rad per unit action, knees 0.35, ankles 0.44, wrists 0.07). g1-walk (uniform 0.25
# rad) did not lengthen its episodes in 1.9 M samples: its ankles, at kp 28.5, need a 0.5 rad
# error to hold the robot, two unit actions away.
# hmimic train --config pipelines/configs/g1-effort.yaml --robot g1 \
#     --index data/processed/retarget-g1-walk/index.json -o runs/g1-effort
extends: g1-walk.yaml
policy:
  action_scale_by: effort
