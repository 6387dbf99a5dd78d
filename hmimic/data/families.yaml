# Default key-joint maps of known BVH skeleton families: role -> source joint.
# A family is chosen when all its `signature` joints and all its role joints exist in the file.
# End Sites are named "<parent>_End". Roles are joined with the robot config's roles.
cmu_motionbuilder:
  description: CMU/cgspeed MotionBuilder-friendly (Hips, LHipJoint, LeftUpLeg, LowerBack, Neck1)
  signature: [LHipJoint, RHipJoint, LowerBack, Neck1]
  roles: &mb
    pelvis: Hips
    l_hip: LeftUpLeg
    l_knee: LeftLeg
    l_ankle: LeftFoot
    l_toe: LeftToeBase
    r_hip: RightUpLeg
    r_knee: RightLeg
    r_ankle: RightFoot
    r_toe: RightToeBase
    chest: Spine1
    neck: Neck1
    head: Head
    l_shoulder: LeftArm
    l_elbow: LeftForeArm
    l_wrist: LeftHand
    r_shoulder: RightArm
    r_elbow: RightForeArm
    r_wrist: RightHand
sfu:
  description: SFU / Vicon-style (Hips, LeftUpLeg, Spine, Spine1, Neck, Head; no hip joints)
  signature: [Hips, LeftUpLeg, Spine, Spine1, Neck, Head]
  roles:
    <<: *mb
    neck: Neck
cmu_3dsmax:
  description: CMU/cgspeed 3dsMax-friendly (LeftHip, LeftKnee, Chest2, lowerneck)
  signature: [LeftHip, LeftKnee, Chest2, lowerneck]
  roles:
    pelvis: Hips
    l_hip: LeftHip
    l_knee: LeftKnee
    l_ankle: LeftAnkle
    l_toe: LeftToe
    r_hip: RightHip
    r_knee: RightKnee
    r_ankle: RightAnkle
    r_toe: RightToe
    chest: Chest2
    neck: Neck
    head: Head
    l_shoulder: LeftShoulder
    l_elbow: LeftElbow
    l_wrist: LeftWrist
    r_shoulder: RightShoulder
    r_elbow: RightElbow
    r_wrist: RightWrist
cmu_daz:
  description: CMU/cgspeed DAZ-friendly (hip, abdomen, lThigh, lShin, lShldr; no toe joint)
  signature: [hip, abdomen, lThigh, lShin]
  roles:
    pelvis: hip
    l_hip: lThigh
    l_knee: lShin
    l_ankle: lFoot
    l_toe: lFoot_End
    r_hip: rThigh
    r_knee: rShin
    r_ankle: rFoot
    r_toe: rFoot_End
    chest: chest
    neck: neck
    head: head
    l_shoulder: lShldr
    l_elbow: lForeArm
    l_wrist: lHand
    r_shoulder: rShldr
    r_elbow: rForeArm
    r_wrist: rHand
mass_character1:
  description: MotionBuilder "Character1_*" rig as shipped with MASS (with *_RIGMESH helpers)
  signature: [Character1_Hips, Character1_LeftUpLeg, Character1_Spine1]
  roles:
    pelvis: Character1_Hips
    l_hip: Character1_LeftUpLeg
    l_knee: Character1_LeftLeg
    l_ankle: Character1_LeftFoot
    l_toe: Character1_LeftToeBase
    r_hip: Character1_RightUpLeg
    r_knee: Character1_RightLeg
    r_ankle: Character1_RightFoot
    r_toe: Character1_RightToeBase
    chest: Character1_Spine1
    neck: Character1_Neck
    head: Character1_Head
    l_shoulder: Character1_LeftArm
    l_elbow: Character1_LeftForeArm
    l_wrist: Character1_LeftHand
    r_shoulder: Character1_RightArm
    r_elbow: Character1_RightForeArm
    r_wrist: Character1_RightHand
