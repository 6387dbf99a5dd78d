# Robot spec of the Unitree G1 (29 DoF, rev 1.0; MJCF from the mjlab 1.6.0 wheel), schema
# hmimic.robot_spec v1 (hmimic/robot/spec.py). Paths are relative to the data dir; licences and
# the actuator figures' origin in robots/unitree_g1/SOURCES.md.
name: unitree_g1
model: robots/unitree_g1/g1.xml
base_link: pelvis
# No locked joints: all 29 hinges are actuated (observation 96-d, style feature 74-d).
locked_joints: {}
nominal_q: {}
# Extra frames [m]. The seven foot capsules of each foot lie at z = -0.025 with radius 0.01 in
# the ankle roll link, x from -0.054 to 0.132: the sole frame sits under their middle, the toe
# at the ball of the foot. The head sits on the torso (head collision sphere at z 0.43); G1 has
# no neck joint, so it has no `neck` role (the head's parent key joint is the chest). The
# waist joints sit at the pelvis (bone ratio pelvis->chest about 0.2, chest->head about 2.4
# against a human): key points must be joints or links on the tree, not extra frames.
extra_frames:
  L_SOLE: {parent: left_ankle_roll_link, xyz: [0.039, 0.0, -0.035]}
  R_SOLE: {parent: right_ankle_roll_link, xyz: [0.039, 0.0, -0.035]}
  L_TOE: {parent: left_ankle_roll_link, xyz: [0.12, 0.0, -0.035]}
  R_TOE: {parent: right_ankle_roll_link, xyz: [0.12, 0.0, -0.035]}
  HEAD: {parent: torso_link, xyz: [0.0, 0.0, 0.43]}
roles:
  pelvis: pelvis
  l_hip: left_hip_pitch_joint
  l_knee: left_knee_joint
  l_ankle: left_ankle_pitch_joint
  l_toe: L_TOE
  r_hip: right_hip_pitch_joint
  r_knee: right_knee_joint
  r_ankle: right_ankle_pitch_joint
  r_toe: R_TOE
  chest: waist_pitch_joint
  head: HEAD
  l_shoulder: left_shoulder_pitch_joint
  l_elbow: left_elbow_joint
  l_wrist: left_wrist_roll_joint
  r_shoulder: right_shoulder_pitch_joint
  r_elbow: right_elbow_joint
  r_wrist: right_wrist_roll_joint
end_effectors:
  l_wrist: left_wrist_yaw_link
  r_wrist: right_wrist_yaw_link
  l_ankle: L_SOLE
  r_ankle: R_SOLE
  head: HEAD
feet:
  left: {sole: L_SOLE, link: left_ankle_roll_link, geoms: "left_foot[1-7]_collision"}
  right: {sole: R_SOLE, link: right_ankle_roll_link, geoms: "right_foot[1-7]_collision"}
# mjlab's knees-bent keyframe.
stand_q:
  left_hip_pitch_joint: -0.312
  right_hip_pitch_joint: -0.312
  left_knee_joint: 0.669
  right_knee_joint: 0.669
  left_ankle_pitch_joint: -0.363
  right_ankle_pitch_joint: -0.363
  left_elbow_joint: 0.6
  right_elbow_joint: 0.6
  left_shoulder_roll_joint: 0.2
  right_shoulder_roll_joint: -0.2
  left_shoulder_pitch_joint: 0.2
  right_shoulder_pitch_joint: 0.2
# Position actuators after mjlab: armature = the motor's reflected rotor inertia through its
# two-stage planetary gear, I1 (g2 g3)^2 + I2 g3^2 + I3; kp = armature (2 pi 10 Hz)^2;
# kd = 2 x 2.0 x armature x (2 pi 10 Hz). Effort and velocity limits: Unitree's motor figures.
actuators:
  # 7520-22 motors
  - {joints: ".*_hip_roll_joint|.*_knee_joint", kp: 99.0984, kd: 6.3088, effort_nm: 139.0, velocity_rad_s: 20.0,
     armature_kgm2: 0.0251019}
  # 7520-14 motors
  - {joints: ".*_hip_pitch_joint|.*_hip_yaw_joint|waist_yaw_joint", kp: 40.1792, kd: 2.55789, effort_nm: 88.0, velocity_rad_s: 32.0,
     armature_kgm2: 0.0101775}
  # two 5020 motors through a linkage (nominal 1:1: armature, gains and effort doubled)
  - {joints: "waist_(pitch|roll)_joint|.*_ankle_(pitch|roll)_joint", kp: 28.5012, kd: 1.81445, effort_nm: 50.0, velocity_rad_s: 37.0,
     armature_kgm2: 0.00721945}
  # 4010 motors
  - {joints: ".*_wrist_(pitch|yaw)_joint", kp: 16.7783, kd: 1.06814, effort_nm: 5.0, velocity_rad_s: 22.0,
     armature_kgm2: 0.00425}
  # 5020 motors
  - {joints: ".*_(shoulder_(pitch|roll|yaw)|elbow|wrist_roll)_joint", kp: 14.2506, kd: 0.907223, effort_nm: 25.0, velocity_rad_s: 37.0,
     armature_kgm2: 0.00360972}
# A base lower than this (above the ground under it) ends an episode as a fall.
termination_height_m: 0.35
