# Robot spec of JSK's JAXON (JVRC release), schema hmimic.robot_spec v1 (hmimic/robot/spec.py).
# Paths are relative to the data dir.
name: JAXON_JVRC
model: robots/JAXON_JVRC/JAXON_JVRC.urdf
vrml: robots/JAXON_JVRC/JAXON_JVRCmain.wrl
hull_dir: robots/JAXON_JVRC/convex_hull
base_link: BODY
# Masses: the URDF's (total 131.7 kg, BODY 22.7 kg). The VRML main model of a later revision
# gives BODY 17.38 kg ("13.38+4kg") and 112.9 kg in all; JAXON's published weight is about
# 127 kg, which the URDF is closer to, and the URDF is the file a user passes on the CLI.
# hmimic therefore uses the URDF's masses and inertias; the VRML is read for rotor data only.
# Locked joints and the value they are held at [rad]: head, gripper fingers, lidar spinner.
# 38 URDF joints - 7 locked = 31 actuated, matching the paper's 102-d observation.
locked_joints:
  HEAD_JOINT0: 0.0
  HEAD_JOINT1: 0.0
  motor_joint: 0.0
  LARM_F_JOINT0: 0.0
  LARM_F_JOINT1: 0.0
  RARM_F_JOINT0: 0.0
  RARM_F_JOINT1: 0.0
# Nominal configuration overrides [rad]; every other joint is 0 clamped into its limits
# (so LARM_JOINT2 / RARM_JOINT2, whose limits exclude 0, sit at +-0.2762: arms abducted).
nominal_q: {}
# Extra frames [m] in the parent link's frame. Sole height -0.096 is the lowest vertex of the
# LLEG_LINK5 / RLEG_LINK5 convex hulls (tested); toes sit on the sole at the ball of the foot.
extra_frames:
  L_SOLE: {parent: LLEG_LINK5, xyz: [0.0, 0.0, -0.096]}
  R_SOLE: {parent: RLEG_LINK5, xyz: [0.0, 0.0, -0.096]}
  L_TOE: {parent: LLEG_LINK5, xyz: [0.09, 0.0, -0.096]}
  R_TOE: {parent: RLEG_LINK5, xyz: [0.09, 0.0, -0.096]}
  L_HAND: {parent: LARM_LINK7, xyz: [0.0, 0.0, -0.1]}
  R_HAND: {parent: RARM_LINK7, xyz: [0.0, 0.0, -0.1]}
# Role -> robot frame, joined with a skeleton family's role -> source joint map by `bind`.
roles:
  pelvis: BODY
  l_hip: LLEG_JOINT2
  l_knee: LLEG_JOINT3
  l_ankle: LLEG_JOINT4
  l_toe: L_TOE
  r_hip: RLEG_JOINT2
  r_knee: RLEG_JOINT3
  r_ankle: RLEG_JOINT4
  r_toe: R_TOE
  chest: CHEST_JOINT2
  neck: HEAD_JOINT0
  head: HEAD_JOINT1
  l_shoulder: LARM_JOINT2
  l_elbow: LARM_JOINT4
  l_wrist: LARM_JOINT7
  r_shoulder: RARM_JOINT2
  r_elbow: RARM_JOINT4
  r_wrist: RARM_JOINT7
# End effectors: role of the key joint they are anchored to -> robot frame whose pose is the goal.
end_effectors:
  l_wrist: LARM_LINK7
  r_wrist: RARM_LINK7
  l_ankle: L_SOLE
  r_ankle: R_SOLE
  head: HEAD_LINK1
# Standing pose of the synthesised stand clip (HumanMimic's hand-designed stand motion) [rad]:
# the torso's centre of mass sits about 11 cm behind the hips, so a symmetric crouch tips
# backwards; this bent-knee stance keeps it over the feet.
stand_q:
  LLEG_JOINT2: -0.265
  LLEG_JOINT3: 0.70
  LLEG_JOINT4: -0.435
  RLEG_JOINT2: -0.265
  RLEG_JOINT3: 0.70
  RLEG_JOINT4: -0.435
# Retargeting ranges [rad], inside the URDF's: JAXON's elbows (JOINT4) also bend 60 deg the
# wrong way (upper limit +1.047), and from the straight nominal arm the IK took that branch for
# the CMU 02_01 walk's left arm, with the upper-arm roll at +2.19 rad to compensate (the same
# hand position; measured: mean elbow +0.72 rad there, -0.4 to -2.1 in every other clip). A
# human elbow flexes only. The simulator keeps the URDF's limits.
retarget_q_limits:
  LARM_JOINT4: [-2.19006, 0.0]
  RARM_JOINT4: [-2.19006, 0.0]
# Feet: the sole frame, the link carrying the foot's collision box (fitted to the link's hull).
feet:
  left: {sole: L_SOLE, link: LLEG_LINK5}
  right: {sole: R_SOLE, link: RLEG_LINK5}
# Position actuators: tau = kp (q* - q) - kd dq, clipped at the URDF effort limit; armature from
# the VRML rotors (gear_ratio^2 x rotor inertia). Measured (tests/sim): with leg kp 2500 JAXON
# tips over backwards from the bent-knee stance within 2 s (hip, knee and ankle compliances in
# series fall below the pendulum's m g h of about 1,300 N m/rad); kp 5000 holds it.
actuators:
  - {joints: "LLEG_.*", kp: 5000.0, kd: 50.0}
  - {joints: "RLEG_.*", kp: 5000.0, kd: 50.0}
  - {joints: "CHEST_.*", kp: 5000.0, kd: 50.0}
  - {joints: "LARM_.*", kp: 600.0, kd: 6.0}
  - {joints: "RARM_.*", kp: 600.0, kd: 6.0}
# A base lower than this (above the ground under it) ends an episode as a fall.
termination_height_m: 0.5
